#!/usr/bin/env bash
# docs/images/brdf/*.png: brass under each model, the light at 45 degrees,
# 256-pixel panels (docs/brdf-view.md, "Brass under each model").
#
#     bash docs/images/brdf/make.sh [GLINT]     # default target/release/glint
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
glint=${1:-$here/../../../target/release/glint}
for model in blinn-phong phong lambert blinn-phong-normalized cook-torrance ward gooch toon; do
    "$glint" brdf brass --model "$model" --light 45 --size 256 -o "$here/brass_$model.png"
done
# Oren-Nayar's default sigma = 0 is Lambert: draw it at sigma = 20, a
# material of a scene.
scene=$(mktemp --suffix=.toml)
trap 'rm -f "$scene"' EXIT
cat > "$scene" <<'TOML'
[materials.rough]
preset = "brass"
model = "oren-nayar"
sigma = 20.0

[[objects]]
name = "rough"
shape = "sphere"
material = "rough"
TOML
"$glint" brdf rough --scene "$scene" --light 45 --size 256 -o "$here/brass_oren-nayar.png"
