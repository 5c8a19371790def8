//! `glint materials`: the named material presets, as a table or as JSON.

use clap::Args;
use glint::material::{Preset, PRESETS};
use glint::Result;
use serde_json::{json, Value};

use crate::common::{json_number, json_vec3, print_stdout, text_number, text_vec3};

/// The arguments of `glint materials`.
#[derive(Debug, Args)]
pub struct MaterialsArgs {
    /// Print one JSON array of objects instead of a table
    #[arg(long)]
    pub json: bool,
}

/// Run `glint materials`.
pub fn run(args: &MaterialsArgs) -> Result<()> {
    if args.json {
        let presets: Vec<Value> = PRESETS.iter().map(preset_json).collect();
        print_stdout(&format!("{}\n", Value::Array(presets)))
    } else {
        print_stdout(&table(PRESETS))
    }
}

fn preset_json(preset: &Preset) -> Value {
    let m = &preset.material;
    json!({
        "name": preset.name,
        "ambient": json_vec3(m.ambient),
        "diffuse": json_vec3(m.diffuse),
        "specular": json_vec3(m.specular),
        "shininess": json_number(m.shininess),
        "source": preset.source,
    })
}

/// The presets as a text table with aligned columns and a header row.
fn table(presets: &[Preset]) -> String {
    let header = ["name", "ambient", "diffuse", "specular", "shininess", "source"].map(str::to_string);
    let rows: Vec<[String; 6]> = presets
        .iter()
        .map(|p| {
            let m = &p.material;
            [
                p.name.to_string(),
                text_vec3(m.ambient),
                text_vec3(m.diffuse),
                text_vec3(m.specular),
                text_number(m.shininess),
                p.source.to_string(),
            ]
        })
        .collect();
    let mut widths = [0usize; 6];
    for row in std::iter::once(&header).chain(&rows) {
        for (width, cell) in widths.iter_mut().zip(row) {
            *width = (*width).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    for row in std::iter::once(&header).chain(&rows) {
        let cells: Vec<String> = row.iter().zip(widths).map(|(cell, width)| format!("{cell:<width$}")).collect();
        out.push_str(cells.join("  ").trim_end());
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_lists_every_preset_aligned() {
        let text = table(PRESETS);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), PRESETS.len() + 1);
        assert!(lines[0].starts_with("name "));
        let brass = lines.iter().find(|l| l.starts_with("brass ")).expect("brass row");
        assert!(brass.contains("(0.329412, 0.223529, 0.027451)"), "{brass}");
        assert!(brass.contains("27.8974"), "{brass}");
        // The ambient column starts at the same offset on every line.
        let column = lines[0].find("ambient").unwrap();
        assert!(lines.iter().skip(1).all(|l| l.as_bytes()[column] == b'('), "{text}");
    }

    #[test]
    fn json_has_the_values() {
        let brass = PRESETS.iter().find(|p| p.name == "brass").unwrap();
        let value = preset_json(brass);
        assert_eq!(value["shininess"], 27.8974);
        assert_eq!(value["diffuse"], json!([0.780392, 0.568627, 0.113725]));
    }
}
