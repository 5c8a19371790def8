//! The vertex stage: object space to world space once per scene
//! ([`WorldGeometry`]), world to clip space and Gouraud vertex lighting once
//! per view ([`VertexOutputs`]).
//!
//! Design rule: lighting happens in world space. The view transform is rigid,
//! so lengths and angles, and hence the equation's value, are the same as in
//! OpenGL's eye space; world space lets many views share one prepared scene.

use std::collections::HashMap;

use super::queue::for_each_claimed;
use glam::{Mat3, Vec3, Vec4};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{Error, Result};
use crate::material::Brdf;
use crate::material::Material;
use crate::scene::Scene;
use crate::shade::PackedParams;
use crate::shade::{
    light, with_color, LaneMaterials, LightSet, LitMaterial, MaterialLightTable, Surface, Terms, Viewer,
};
use crate::wide::isa::{F8Ops, Isa};
use crate::wide::V3;

/// The most triangles a scene may have: setup triangles are addressed by
/// 32-bit indices (see [`super::raster::SetupList`]).
pub const MAX_TRIANGLES: usize = 1 << 29;

/// All objects of a scene moved to world space and concatenated.
#[derive(Debug, Clone, Default)]
pub struct WorldGeometry {
    /// World-space vertex positions.
    pub positions: Vec<Vec3>,
    /// World-space unit vertex normals (inverse transpose, renormalized).
    pub normals: Vec<Vec3>,
    /// Per-vertex colours, `w = 1` where the object has them (they replace
    /// the material's ambient and diffuse) and `w = 0` where it has not;
    /// empty when no object has vertex colours.
    pub colors: Vec<Vec4>,
    /// Per-vertex texture coordinates (zero where an object has none);
    /// empty when no object has them.
    pub texcoords: Vec<glam::Vec2>,
    /// The scene's texture maps ([`Material::maps`] index them).
    pub textures: Vec<crate::texture::TextureMap>,
    /// Whether any of `materials` has a texture map: shading then builds the
    /// lanes of such a material per block (a per-block choice).
    pub textured: bool,
    /// The material of each vertex (a vertex shared by triangles of several
    /// materials is split, so Gouraud lighting has one material per vertex).
    pub vertex_material: Vec<u32>,
    /// Triangles into the arrays above, counter-clockwise from the front.
    pub triangles: Vec<[u32; 3]>,
    /// The material of each triangle.
    pub triangle_material: Vec<u32>,
    /// The scene object each triangle comes from.
    pub triangle_object: Vec<u32>,
    /// The tangent of each triangle, before its projection onto the surface
    /// (the anisotropic models' `alpha[0]` direction): the object's
    /// `tangent` where given, else the triangle's unit `dp/du` from its texture
    /// coordinates (the world-space derivative of position along `u`, as
    /// Mitsuba and pbrt take it), else `+x`. Empty, and the object's tangent
    /// read from [`Self::params`] instead, unless some object whose mesh has
    /// texture coordinates and no `tangent` uses a model that reads one.
    pub tangents: Vec<Vec3>,
    /// Per vertex, for Gouraud lighting: the normalized sum of the unit
    /// `dp/du` of the triangles that use it (`+x` where they cancel), or its
    /// object's tangent as [`Self::tangents`] has it. Empty when `tangents`
    /// is.
    pub vertex_tangents: Vec<Vec3>,
    /// Per vertex, the tangent frame of normal maps: `xyz` the world-space
    /// unit tangent along `dp/ds`, `w` the bitangent's sign (`B = w N x T`
    /// along `dp/dt`, glTF's `TANGENT` convention), MikkTSpace's per-vertex
    /// tangents of the object's mesh ([`crate::mesh::tangents`]) moved to
    /// world space (`w` negated under a mirroring transform); zero where
    /// the object has no normal map or no texture coordinates. Empty when
    /// no material has a normal map.
    pub frame_tangents: Vec<Vec4>,
    /// The distinct materials the triangles use (identical slots of
    /// different objects share one entry, and so one row of the scene's
    /// light table).
    pub materials: Vec<Material>,
    /// The model parameters of each of `materials` on its object (with the
    /// object's `tangent`: materials of objects with different tangents are
    /// distinct), as the light loop reads them.
    pub params: Vec<PackedParams>,
}

/// Indices of the distinct materials seen so far, by their bits.
#[derive(Default)]
struct DistinctMaterials(HashMap<Vec<u32>, u32>);

/// Every value of material `m` on an object of tangent `t`, as bits.
fn material_key(m: &Material, t: Vec3) -> Vec<u32> {
    use crate::material::Fresnel;
    let q = &m.params;
    let mut floats: Vec<f32> = [m.emission, m.ambient, m.diffuse, m.specular, q.cool, q.warm, t]
        .into_iter()
        .flat_map(|v| v.to_array())
        .collect();
    floats.extend([m.shininess, m.opacity, q.alpha[0], q.alpha[1], q.sigma, q.gooch_alpha, q.gooch_beta, q.rim]);
    floats.extend(q.toon_thresholds);
    let (ior, extinction) = match q.fresnel {
        Fresnel::Schlick => (Vec3::splat(-1.0), Vec3::splat(-1.0)),
        Fresnel::Exact { ior, extinction } => (ior, extinction),
    };
    floats.extend(ior.to_array().into_iter().chain(extinction.to_array()));
    let mut key: Vec<u32> = floats.into_iter().map(f32::to_bits).collect();
    let map = |id: Option<crate::texture::TextureId>| id.map_or(0, |id| id.index() as u32 + 1);
    let maps = &m.maps;
    key.extend([maps.diffuse, maps.ambient, maps.specular, maps.emission, maps.shininess, maps.opacity].map(map));
    key.extend([maps.normal, maps.bump, maps.metallic_roughness, maps.occlusion].map(map));
    let mr =
        q.metal_rough.map_or([-1.0; 5], |f| [f.base_color.x, f.base_color.y, f.base_color.z, f.metallic, f.roughness]);
    key.extend(mr.map(f32::to_bits));
    key.extend([
        m.brdf.map_or(0, |b| b as u32 + 1),
        q.distribution as u32,
        q.geometry as u32,
        q.ward as u32,
        u32::from(q.toon_count),
    ]);
    key
}

impl DistinctMaterials {
    /// The index of `m` on an object of tangent `t` in `materials`, pushed
    /// there (and its parameters to `params`) if new.
    fn intern(&mut self, materials: &mut Vec<Material>, params: &mut Vec<PackedParams>, m: Material, t: Vec3) -> u32 {
        *self.0.entry(material_key(&m, t)).or_insert_with(|| {
            materials.push(m);
            params.push(PackedParams::new(&m, t));
            materials.len() as u32 - 1
        })
    }
}

impl WorldGeometry {
    /// Validate every object of `scene` and move it to world space.
    pub fn new(scene: &Scene) -> Result<WorldGeometry> {
        let mut world = WorldGeometry::default();
        let mut distinct = DistinctMaterials::default();
        let any_colors = scene.objects.iter().any(|o| !o.mesh.colors.is_empty());
        let any_texcoords = scene.objects.iter().any(|o| !o.mesh.texcoords.is_empty());
        let normal_mapped = |o: &crate::scene::Object| o.materials.iter().any(|m| m.maps.normal.is_some());
        let any_normal_maps = scene.objects.iter().any(normal_mapped);
        world.reserve(scene, any_colors)?;
        world.textures = scene.textures.maps().to_vec();
        for (object_index, object) in scene.objects.iter().enumerate() {
            let field = format!("objects[{object_index}]");
            let mesh = &*object.mesh;
            mesh.validate().map_err(|e| match e {
                Error::Field { path, field: f, message } => {
                    Error::Field { path, field: format!("{field} ({}): {f}", object.name), message }
                }
                other => other,
            })?;
            // The object's own rules (materials, transform), in one place.
            object.validate().map_err(|e| e.under(&field))?;
            for (i, material) in object.materials.iter().enumerate() {
                let maps = &material.maps;
                let all = crate::texture::MapSlot::ALL.map(|slot| maps.get(slot));
                if all.iter().flatten().any(|&id| !scene.textures.contains(id)) {
                    return Err(Error::field(
                        format!("{field}.materials[{i}].maps"),
                        "refers to a texture not in the scene's texture table",
                    ));
                }
            }
            let m = object.world_from_object;
            let linear = Mat3::from_mat4(m);
            let det = linear.determinant();
            let normal_from_object = linear.inverse().transpose();
            // A mirroring transform turns counter-clockwise into clockwise;
            // swap two corners so front faces stay front faces.
            let mirrored = det < 0.0;

            // The object's slots as indices into the scene's distinct
            // materials, interned as its triangles use them.
            let slots = object.materials.len() as u32;
            let mut slot_index: Vec<Option<u32>> = vec![None; object.materials.len()];
            let mut slot_material = |slot: u32, materials: &mut Vec<Material>, params: &mut Vec<PackedParams>| -> u32 {
                *slot_index[slot as usize].get_or_insert_with(|| {
                    let tangent = object.tangent.unwrap_or(Vec3::X);
                    distinct.intern(materials, params, object.materials[slot as usize], tangent)
                })
            };

            // World vertex index of (object vertex, material); most vertices
            // have one material, so the map holds only the split ones.
            let base = world.positions.len() as u32;
            let mut first_material: Vec<u32> = vec![u32::MAX; mesh.positions.len()];
            let mut split: HashMap<(u32, u32), u32> = HashMap::new();
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                world.positions.push(m.transform_point3(*p));
                world.normals.push((normal_from_object * *n).normalize_or_zero());
            }
            world.vertex_material.extend(std::iter::repeat_n(u32::MAX, mesh.positions.len()));
            if any_normal_maps {
                if normal_mapped(object) && !mesh.texcoords.is_empty() {
                    let sign = if mirrored { -1.0 } else { 1.0 };
                    let object_tangents = crate::mesh::tangents::generate(
                        &mesh.positions,
                        &mesh.normals,
                        &mesh.texcoords,
                        &mesh.triangles,
                    );
                    world.frame_tangents.extend(
                        object_tangents.iter().map(|t| (linear * t.truncate()).normalize_or_zero().extend(t.w * sign)),
                    );
                } else {
                    world.frame_tangents.extend(std::iter::repeat_n(Vec4::ZERO, mesh.positions.len()));
                }
            }
            if any_texcoords {
                if mesh.texcoords.is_empty() {
                    world.texcoords.extend(std::iter::repeat_n(glam::Vec2::ZERO, mesh.positions.len()));
                } else {
                    world.texcoords.extend_from_slice(&mesh.texcoords);
                }
            }
            if any_colors {
                if mesh.colors.is_empty() {
                    world.colors.extend(std::iter::repeat_n(Vec4::ZERO, mesh.positions.len()));
                } else {
                    world.colors.extend(mesh.colors.iter().map(|c| c.extend(1.0)));
                }
            }
            for (t, tri) in mesh.triangles.iter().enumerate() {
                let slot = mesh.triangle_materials.get(t).copied().unwrap_or(0).min(slots - 1);
                let material = slot_material(slot, &mut world.materials, &mut world.params);
                let mut out = [0u32; 3];
                for (corner, &v) in tri.iter().enumerate() {
                    let assigned = &mut first_material[v as usize];
                    if *assigned == u32::MAX || *assigned == material {
                        *assigned = material;
                        world.vertex_material[(base + v) as usize] = material;
                        out[corner] = base + v;
                    } else {
                        out[corner] = *split.entry((v, material)).or_insert_with(|| {
                            let idx = world.positions.len() as u32;
                            world.positions.push(world.positions[(base + v) as usize]);
                            world.normals.push(world.normals[(base + v) as usize]);
                            if any_colors {
                                world.colors.push(world.colors[(base + v) as usize]);
                            }
                            if any_texcoords {
                                world.texcoords.push(world.texcoords[(base + v) as usize]);
                            }
                            if any_normal_maps {
                                world.frame_tangents.push(world.frame_tangents[(base + v) as usize]);
                            }
                            world.vertex_material.push(material);
                            idx
                        });
                    }
                }
                if mirrored {
                    out.swap(1, 2);
                }
                world.triangles.push(out);
                world.triangle_material.push(material);
                world.triangle_object.push(object_index as u32);
            }
            // Vertices no triangle uses still need a valid material index.
            for vm in &mut world.vertex_material[base as usize..] {
                if *vm == u32::MAX {
                    *vm = slot_material(0, &mut world.materials, &mut world.params);
                }
            }
        }
        world.textured = world.materials.iter().any(|m| m.maps.any());
        world.tangents_from_texcoords(scene)?;
        if world.positions.len() > u32::MAX as usize / 2 {
            return Err(Error::field("objects", "too many vertices (at most 2^31)"));
        }
        if world.triangles.len() > MAX_TRIANGLES {
            return Err(Error::field("objects", format!("too many triangles (at most {MAX_TRIANGLES})")));
        }
        Ok(world)
    }

    /// Fill [`Self::tangents`] and [`Self::vertex_tangents`] where some
    /// object takes its tangents from its texture coordinates.
    fn tangents_from_texcoords(&mut self, scene: &Scene) -> Result<()> {
        use crate::budget::try_reserve;
        let default = scene.shading.model;
        // Only the anisotropic lobes turn with the tangent.
        let reads_tangent = |o: &crate::scene::Object| {
            o.materials.iter().any(|m| {
                crate::shade::brdf::needs_tangent(m.brdf.unwrap_or(default)) && m.params.alpha[0] != m.params.alpha[1]
            })
        };
        let from_texcoords = |o: &crate::scene::Object| o.tangent.is_none() && !o.mesh.texcoords.is_empty();
        if !scene.objects.iter().any(|o| from_texcoords(o) && reads_tangent(o)) {
            return Ok(());
        }
        try_reserve(&mut self.tangents, self.triangles.len(), "triangle tangents")?;
        try_reserve(&mut self.vertex_tangents, self.positions.len(), "vertex tangents")?;
        for (t, &object) in self.triangles.iter().zip(&self.triangle_object) {
            let object = &scene.objects[object as usize];
            let tangent = match object.tangent {
                Some(given) => given,
                None if object.mesh.texcoords.is_empty() => Vec3::X,
                None => {
                    let p = t.map(|i| self.positions[i as usize]);
                    let uv = t.map(|i| self.texcoords[i as usize]);
                    dp_du(p, uv).unwrap_or(Vec3::X)
                }
            };
            self.tangents.push(tangent);
        }
        // A vertex belongs to one object: it sums its triangles' unit dp/du,
        // or takes its object's one tangent as the triangles do.
        self.vertex_tangents.resize(self.positions.len(), Vec3::ZERO);
        let mut summed = vec![false; self.positions.len()];
        for ((t, tangent), &object) in self.triangles.iter().zip(&self.tangents).zip(&self.triangle_object) {
            let by_texcoords = from_texcoords(&scene.objects[object as usize]);
            for &i in t {
                let v = &mut self.vertex_tangents[i as usize];
                if by_texcoords {
                    *v += tangent.normalize_or_zero();
                    summed[i as usize] = true;
                } else {
                    *v = *tangent;
                }
            }
        }
        for (v, summed) in self.vertex_tangents.iter_mut().zip(summed) {
            if summed {
                *v = v.try_normalize().unwrap_or(Vec3::X);
            }
        }
        Ok(())
    }

    /// Room for every object's vertices and triangles, reserved fallibly
    /// (vertices split between materials may still grow the arrays).
    fn reserve(&mut self, scene: &Scene, any_colors: bool) -> Result<()> {
        use crate::budget::try_reserve;
        let vertices: usize = scene.objects.iter().map(|o| o.mesh.positions.len()).sum();
        let triangles: usize = scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
        try_reserve(&mut self.positions, vertices, "world-space positions")?;
        try_reserve(&mut self.normals, vertices, "world-space normals")?;
        try_reserve(&mut self.vertex_material, vertices, "vertex materials")?;
        if any_colors {
            try_reserve(&mut self.colors, vertices, "vertex colours")?;
        }
        try_reserve(&mut self.triangles, triangles, "world-space triangles")?;
        try_reserve(&mut self.triangle_material, triangles, "triangle materials")?;
        try_reserve(&mut self.triangle_object, triangles, "triangle objects")
    }

    /// The material of vertex `i`, with its vertex colour applied.
    #[inline]
    pub fn vertex_material(&self, i: usize) -> Material {
        let m = self.materials[self.vertex_material[i] as usize];
        match self.colors.get(i) {
            Some(c) => with_color(m, *c),
            None => m,
        }
    }

    /// The unit geometric normal of triangle `t` (counter-clockwise winding).
    #[inline]
    pub fn face_normal(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.triangles[t].map(|i| self.positions[i as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    }

    /// The centroid of triangle `t`.
    #[inline]
    pub fn centroid(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.triangles[t].map(|i| self.positions[i as usize]);
        (a + b + c) / 3.0
    }
}

/// The unit `dp/du` of a triangle with corners `p` and texture coordinates
/// `uv`: the solution of `p1 - p0 = dp/du du1 + dp/dv dv1`, `p2 - p0 = dp/du
/// du2 + dp/dv dv2` (Mitsuba's and pbrt's triangle derivatives). `None` where
/// the texture coordinates are degenerate (collinear) or the derivative is.
pub fn dp_du(p: [Vec3; 3], uv: [glam::Vec2; 3]) -> Option<Vec3> {
    let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let det = d1.x * d2.y - d1.y * d2.x;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    ((e1 * d2.y - e2 * d1.y) / det).try_normalize()
}

/// Lit colours (and, when asked for, their terms) of one side of a surface.
#[derive(Debug, Clone, Default)]
pub struct LitSide {
    /// The colour clamped to [0, 1], as OpenGL clamps vertex colours.
    pub color: Vec<Vec3>,
    /// The unclamped terms; empty unless term AOVs were asked for.
    pub terms: Vec<Terms>,
}

/// Items lit per rayon task: large enough to amortize the task, small
/// enough to balance two or more threads.
const LIGHT_CHUNK: usize = 1024;

/// One item to light: index into the materials, the colour that replaces
/// the material's (see [`with_color`]) if any, position, unit normal, and
/// the tangent where the scene has per-triangle ones.
type Item = (u32, Option<Vec4>, Vec3, Vec3, Option<Vec3>);

/// Which vertices' lit colours the set-up triangles read, per side: a flag
/// per run of eight vertices (the lanes lit together), set by the setup of
/// every triangle that uses a vertex of the run.
///
/// Flags are only ever set to `true` during a view, by any number of
/// threads at once, so relaxed stores suffice and the result does not
/// depend on their order.
#[derive(Debug, Default)]
pub struct NeededVertices {
    /// Front colours needed, per run of eight vertices.
    pub front: Vec<AtomicBool>,
    /// Back colours needed (two-sided lighting only), per run of eight.
    pub back: Vec<AtomicBool>,
}

impl NeededVertices {
    /// Clear for `count` vertices, back flags only when `two_sided`.
    pub fn reset(&mut self, count: usize, two_sided: bool) {
        let clear = |flags: &mut Vec<AtomicBool>, n: usize| {
            flags.truncate(n);
            flags.iter().for_each(|f| f.store(false, Ordering::Relaxed));
            flags.resize_with(n, || AtomicBool::new(false));
        };
        clear(&mut self.front, count.div_ceil(8));
        clear(&mut self.back, if two_sided { count.div_ceil(8) } else { 0 });
    }

    /// Mark the corners `corners` of a triangle shown with its back side
    /// lit (`back`) or its front.
    #[inline(always)]
    pub fn mark(&self, corners: [u32; 3], back: bool) {
        let flags = if back { &self.back } else { &self.front };
        for i in corners {
            let flag = &flags[i as usize / 8];
            // Read first: a flag is written once, not once per triangle, so
            // threads marking neighbouring runs do not fight over its line.
            if !flag.load(Ordering::Relaxed) {
                flag.store(true, Ordering::Relaxed);
            }
        }
    }
}

/// Shade `count` items, each given by `item(i)`, eight at a time, writing
/// the clamped colours (and the terms only when `keep_terms`) straight into
/// `out`, whose buffers are reused. With `needed`, runs of eight items none
/// of which is needed are skipped.
#[allow(clippy::too_many_arguments)]
fn light_items<I: Isa, F>(
    isa: I,
    out: &mut LitSide,
    count: usize,
    keep_terms: bool,
    (materials, params): (&[Material], &[PackedParams]),
    item: F,
    lights: &LightSet,
    products: &MaterialLightTable,
    model: Brdf,
    viewer: Viewer,
    needed: Option<&[AtomicBool]>,
) where
    F: Fn(usize) -> Item + Sync,
{
    // Lights items `first..first + color.len()`; `terms` is empty or as long
    // as `color`, in `isa`'s instructions.
    let light_chunk = |first: usize, color: &mut [Vec3], terms: &mut [Terms]| {
        isa.run(
            #[inline(always)]
            || {
                for (g, out) in color.chunks_mut(8).enumerate() {
                    let start = first + 8 * g;
                    let last = start + out.len() - 1;
                    // `start` is a multiple of eight: one flag covers the lanes.
                    if needed.is_some_and(|flags| !flags[start / 8].load(Ordering::Relaxed)) {
                        continue;
                    }
                    // Lanes past the end repeat the last item; their results are dropped.
                    let lanes: [Item; 8] = std::array::from_fn(|i| item((start + i).min(last)));
                    let p = V3 {
                        x: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| lanes[i].2.x)),
                        y: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| lanes[i].2.y)),
                        z: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| lanes[i].2.z)),
                    };
                    let n = V3 {
                        x: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| lanes[i].3.x)),
                        y: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| lanes[i].3.y)),
                        z: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| lanes[i].3.z)),
                    };
                    let colors = lanes[0].1.is_some().then(|| lanes.map(|l| l.1.unwrap_or(Vec4::ZERO)));
                    let material =
                        LitMaterial::new(materials, model, LaneMaterials::PerLane(lanes.map(|l| l.0), colors));
                    let tangent = lanes[0].4.is_some().then(|| V3 {
                        x: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| lanes[i].4.unwrap_or(Vec3::X).x)),
                        y: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| lanes[i].4.unwrap_or(Vec3::X).y)),
                        z: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| lanes[i].4.unwrap_or(Vec3::X).z)),
                    });
                    let surface = Surface { position: p, normal: n, material: &material.lanes, tangent };
                    let products = material.one.map(|m| products.of(m));
                    let shaded = light(isa, &surface, &material.brdf, products, params, lights, viewer);
                    let total = shaded.clamped_total();
                    let [r, g_, b] = [total.x, total.y, total.z].map(|c| c.to_array());
                    for (i, o) in out.iter_mut().enumerate() {
                        *o = Vec3::new(r[i], g_[i], b[i]);
                    }
                    if !terms.is_empty() {
                        terms[8 * g..8 * g + out.len()].copy_from_slice(&shaded.unpack()[..out.len()]);
                    }
                }
            },
        )
    };
    // Every element is overwritten below; resizing only sets the length.
    let LitSide { color, terms } = out;
    color.resize(count, Vec3::ZERO);
    if keep_terms {
        terms.resize(count, Terms::default());
        let mut chunks: Vec<_> = color.chunks_mut(LIGHT_CHUNK).zip(terms.chunks_mut(LIGHT_CHUNK)).enumerate().collect();
        for_each_claimed(&mut chunks, |(c, (color, terms))| light_chunk(*c * LIGHT_CHUNK, color, terms));
    } else {
        terms.clear();
        let mut chunks: Vec<_> = color.chunks_mut(LIGHT_CHUNK).enumerate().collect();
        for_each_claimed(&mut chunks, |(c, color)| light_chunk(*c * LIGHT_CHUNK, color, &mut []));
    }
}

/// Per-view lighting of vertices (and, for faceted shading, of faces).
#[derive(Debug, Clone, Default)]
pub struct VertexOutputs {
    /// Gouraud: per-vertex front colours; flat: per-triangle front colours;
    /// Phong: empty.
    pub front: LitSide,
    /// As `front` for back faces lit with the reversed normal; empty unless
    /// two-sided lighting is on.
    pub back: LitSide,
}

impl VertexOutputs {
    /// For Gouraud and flat interpolation, evaluate the equation at the
    /// vertices or faces (after setup).
    ///
    /// With `needed`, Gouraud lights only the runs of eight vertices it
    /// marks, front colours by `needed.front` and back colours by
    /// `needed.back`; the colours of the others are left as they were
    /// (set-up triangles mark every corner they read, so no picture sees
    /// them).
    #[allow(clippy::too_many_arguments)]
    pub fn light<I: Isa>(
        &mut self,
        isa: I,
        world: &WorldGeometry,
        lights: &LightSet,
        products: &MaterialLightTable,
        interpolation: crate::scene::Interpolation,
        model: Brdf,
        viewer: Viewer,
        two_sided: bool,
        keep_terms: bool,
        needed: Option<&NeededVertices>,
    ) {
        use crate::scene::Interpolation;
        let VertexOutputs { front, back, .. } = self;
        let clear = |side: &mut LitSide| {
            side.color.clear();
            side.terms.clear();
        };
        match interpolation {
            Interpolation::Phong => {
                clear(front);
                clear(back);
            }
            Interpolation::Gouraud => {
                let vertex = |sign: f32| {
                    move |i: usize| {
                        (
                            world.vertex_material[i],
                            world.colors.get(i).copied(),
                            world.positions[i],
                            sign * world.normals[i],
                            world.vertex_tangents.get(i).copied(),
                        )
                    }
                };
                let n = world.positions.len();
                let m = (&world.materials[..], &world.params[..]);
                let front_needed = needed.map(|v| &v.front[..]);
                light_items(isa, front, n, keep_terms, m, vertex(1.0), lights, products, model, viewer, front_needed);
                if two_sided {
                    let back_needed = needed.map(|v| &v.back[..]);
                    light_items(
                        isa,
                        back,
                        n,
                        keep_terms,
                        m,
                        vertex(-1.0),
                        lights,
                        products,
                        model,
                        viewer,
                        back_needed,
                    );
                } else {
                    clear(back);
                }
            }
            Interpolation::Flat => {
                // Faceted: the face normal, lit once at the centroid.
                let face = |sign: f32| {
                    move |t: usize| {
                        // The colour at the centroid: the corners' mean.
                        let color = (!world.colors.is_empty()).then(|| {
                            let c = world.triangles[t].map(|i| world.colors[i as usize]);
                            (c[0] + c[1] + c[2]) / 3.0
                        });
                        let tangent = world.tangents.get(t).copied();
                        (world.triangle_material[t], color, world.centroid(t), sign * world.face_normal(t), tangent)
                    }
                };
                let n = world.triangles.len();
                let m = (&world.materials[..], &world.params[..]);
                light_items(isa, front, n, keep_terms, m, face(1.0), lights, products, model, viewer, None);
                if two_sided {
                    light_items(isa, back, n, keep_terms, m, face(-1.0), lights, products, model, viewer, None);
                } else {
                    clear(back);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    /// `p(u, v) = p0 + a u + b v` solved by hand at the corners.
    #[test]
    fn dp_du_solves_the_corners() {
        let p = [Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 3.0, 0.0)];
        // u along the first edge: a = (2, 0, 0).
        assert_eq!(dp_du(p, [Vec2::ZERO, Vec2::X, Vec2::Y]), Some(Vec3::X));
        // (u, v) = (0, 1) at p1 and (-1, 0) at p2: b = p1 = (2, 0, 0), a = -p2.
        assert_eq!(dp_du(p, [Vec2::ZERO, Vec2::Y, -Vec2::X]), Some(Vec3::NEG_Y));
        // Sheared: (u, v) = (1, 1) at p1, (0, 1) at p2: b = p2, a = p1 - p2.
        let sheared = dp_du(p, [Vec2::ZERO, Vec2::ONE, Vec2::Y]).unwrap();
        assert!((sheared - Vec3::new(2.0, -3.0, 0.0).normalize()).length() < 1e-6);
        // Collinear texture coordinates have no derivative.
        assert_eq!(dp_du(p, [Vec2::ZERO, Vec2::X, 2.0 * Vec2::X]), None);
    }
}
