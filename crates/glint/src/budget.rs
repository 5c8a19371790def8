//! What a render may use, and what it would: the memory budget, the one
//! estimate of a render's memory, and the depth-precision warning.
//!
//! Design rule: a render that would not fit is refused before anything big
//! is allocated, with one message that says what needs how much and how to
//! ask for less; the large buffers that are allocated are reserved
//! fallibly ([`try_resize`]), so a failed allocation is an error and never
//! an abort. The estimate lives here only: [`crate::PreparedScene::new`]
//! checks [`SceneNeeds`] (the meshes, the world-space copy, the cluster
//! bounds, the per-scene light table) and every render checks the scene's
//! part plus [`ViewNeeds`] (frame and AOV buffers, the per-view geometry
//! buffers, the tile scratch), once per render, never per tile.

use std::fmt::Write as _;
use std::sync::{Arc, OnceLock};

use crate::camera::CameraMatrices;
use crate::error::{Error, Result};
use crate::frame::AovSet;
use crate::mesh::Mesh;
use crate::pipeline::raster::{ScreenVertex, SetupTriangle, TileRect, TILE_PIXELS};
use crate::scene::{ImageSettings, Interpolation, Scene, ShadingSettings};
use crate::shade::{LightProducts, Terms};

const KIB: u64 = 1 << 10;
const MIB: u64 = 1 << 20;
const GIB: u64 = 1 << 30;

/// The largest far / near ratio of a perspective camera whose depths the
/// depth buffer (24 bits of mantissa) still separates over the view.
pub const MAX_DEPTH_RATIO: f64 = 1e6;

/// Where a budget's size comes from (said in the refusal).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BudgetSource {
    /// Given by the user (`--max-memory`, `max_memory=`).
    Given,
    /// Most of the machine's physical memory (`MemTotal`).
    PhysicalMemory,
    /// The process's address-space limit (`ulimit -v`, `RLIMIT_AS`).
    AddressSpaceLimit,
    /// The control group's memory limit (`memory.max`).
    CgroupLimit,
    /// Nothing known about the machine: no limit.
    Unknown,
}

/// How many bytes a render may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryBudget {
    bytes: u64,
    source: BudgetSource,
}

impl Default for MemoryBudget {
    /// [`MemoryBudget::machine`].
    fn default() -> Self {
        MemoryBudget::machine()
    }
}

impl MemoryBudget {
    /// A budget of `bytes`, as given by a user.
    pub fn new(bytes: u64) -> MemoryBudget {
        MemoryBudget { bytes, source: BudgetSource::Given }
    }

    /// The default: 7/8 of the least of the machine's physical memory, the
    /// control group's limit and the address-space limit (less 256 MiB
    /// for code, stacks and the allocator's arenas, which that limit also
    /// counts). Read once per process (Linux: `/proc/meminfo`,
    /// `/proc/self/limits`, `/sys/fs/cgroup/memory.max`); where none of
    /// them can be read, no limit.
    pub fn machine() -> MemoryBudget {
        static MACHINE: OnceLock<MemoryBudget> = OnceLock::new();
        *MACHINE.get_or_init(|| {
            let read = |path: &str| std::fs::read_to_string(path).ok();
            let physical = read("/proc/meminfo").and_then(|t| meminfo_total(&t));
            let address_space = read("/proc/self/limits").and_then(|t| limits_address_space(&t));
            let cgroup = read("/sys/fs/cgroup/memory.max").and_then(|t| t.trim().parse::<u64>().ok());
            MemoryBudget::from_limits(physical, cgroup, address_space)
        })
    }

    /// The default budget for a machine with these limits (bytes; `None`
    /// where unknown or unlimited); see [`MemoryBudget::machine`].
    pub fn from_limits(physical: Option<u64>, cgroup: Option<u64>, address_space: Option<u64>) -> MemoryBudget {
        let candidates = [
            (physical, BudgetSource::PhysicalMemory),
            (cgroup, BudgetSource::CgroupLimit),
            (address_space.map(|a| a.saturating_sub(256 * MIB)), BudgetSource::AddressSpaceLimit),
        ];
        candidates
            .into_iter()
            .filter_map(|(bytes, source)| bytes.map(|b| MemoryBudget { bytes: b / 8 * 7, source }))
            .min_by_key(|b| b.bytes)
            .unwrap_or(MemoryBudget { bytes: u64::MAX, source: BudgetSource::Unknown })
    }

    /// Parse a size as `--max-memory` and `max_memory=` take it: bytes
    /// (`1048576`) or a number with a binary unit `K`, `M`, `G` or `T`
    /// (`512M`, `1.5G`; `KiB`/`KB`, `MiB`/`MB`, ... mean the same, any
    /// case). The message says what is wrong, without naming the flag.
    pub fn parse(text: &str) -> std::result::Result<MemoryBudget, String> {
        let trimmed = text.trim();
        let split = trimmed.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(trimmed.len());
        let (number, unit) = trimmed.split_at(split);
        let scale = match unit.trim().to_ascii_lowercase().as_str() {
            "" | "b" => 1,
            "k" | "kb" | "kib" => KIB,
            "m" | "mb" | "mib" => MIB,
            "g" | "gb" | "gib" => GIB,
            "t" | "tb" | "tib" => GIB << 10,
            _ => return Err(format!("`{text}` is not a size: give bytes or a number with K, M, G or T (512M, 4G)")),
        };
        let bad = || format!("`{text}` is not a size: give bytes or a number with K, M, G or T (512M, 4G)");
        let bytes = if scale == 1 {
            number.parse::<u64>().map_err(|_| bad())?
        } else {
            let value: f64 = number.parse().map_err(|_| bad())?;
            let bytes = value * scale as f64;
            if bytes >= u64::MAX as f64 {
                return Err(format!("`{text}` is too large"));
            }
            bytes as u64
        };
        if bytes == 0 {
            return Err(format!("`{text}`: the budget must be more than 0 bytes"));
        }
        Ok(MemoryBudget::new(bytes))
    }

    /// The budget in bytes.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Where it comes from.
    pub fn source(&self) -> BudgetSource {
        self.source
    }

    /// The budget as the refusal says it: "the budget is 4 GiB".
    fn describe(&self) -> String {
        let size = format_bytes(self.bytes);
        match self.source {
            BudgetSource::Given => format!("the budget is {size}"),
            BudgetSource::PhysicalMemory => format!("the budget is {size} (7/8 of this machine's memory)"),
            BudgetSource::AddressSpaceLimit => {
                format!("the budget is {size} (from the address-space limit, ulimit -v)")
            }
            BudgetSource::CgroupLimit => format!("the budget is {size} (7/8 of the control group's memory.max)"),
            BudgetSource::Unknown => format!("the budget is {size}"),
        }
    }
}

/// `MemTotal` of `/proc/meminfo`, in bytes.
fn meminfo_total(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * KIB)
}

/// The soft "Max address space" of `/proc/self/limits`, in bytes; `None`
/// when unlimited.
fn limits_address_space(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    line["Max address space".len()..].split_whitespace().next()?.parse().ok()
}

/// A byte count for people: `512 B`, `3.5 KiB`, `1.2 MiB`, `6.1 GiB`.
pub fn format_bytes(bytes: u64) -> String {
    let (unit, name) = match bytes {
        b if b >= GIB => (GIB, "GiB"),
        b if b >= MIB => (MIB, "MiB"),
        b if b >= KIB => (KIB, "KiB"),
        _ => return format!("{bytes} B"),
    };
    let value = bytes as f64 / unit as f64;
    if (value - value.round()).abs() < 0.05 {
        format!("{} {name}", value.round())
    } else {
        format!("{value:.1} {name}")
    }
}

fn bytes_of<T>(count: usize) -> u64 {
    (count as u64).saturating_mul(std::mem::size_of::<T>() as u64)
}

/// What a prepared scene holds: its meshes (in the [`Scene`], counted
/// once however many objects share them), the world-space copy, the
/// cluster bounds and the light table.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SceneNeeds {
    /// Vertices over all objects.
    pub vertices: u64,
    /// Triangles over all objects.
    pub triangles: u64,
    /// The scene's meshes.
    pub meshes: u64,
    /// The world-space geometry ([`crate::pipeline::vertex::WorldGeometry`]).
    pub world: u64,
    /// The cluster bounds ([`crate::pipeline::cluster::ClusterBounds`]).
    pub clusters: u64,
    /// Rows (materials) and columns (lights) of the light table.
    pub light_table_rows: u64,
    /// Lights in the light table.
    pub light_table_lights: u64,
    /// The light table ([`crate::shade::MaterialLightTable`]).
    pub light_table: u64,
    /// The shadow rays' hierarchy ([`crate::shade::shadow::Occluders`]),
    /// when a light casts shadows.
    pub occluders: u64,
}

/// The memory of one mesh's arrays.
pub fn mesh_bytes(mesh: &Mesh) -> u64 {
    bytes_of::<glam::Vec3>(mesh.positions.len() + mesh.normals.len() + mesh.colors.len())
        + bytes_of::<glam::Vec2>(mesh.texcoords.len())
        + bytes_of::<[u32; 3]>(mesh.triangles.len())
        + bytes_of::<u32>(mesh.triangle_materials.len())
}

/// The memory a built-in shape of `vertices` and `triangles` takes as a
/// mesh, and again in world space: what a scene file asks for before its
/// shapes are built.
pub fn shape_bytes(vertices: u64, triangles: u64) -> u64 {
    // Position, normal and texture coordinate a vertex; three corners a triangle.
    let mesh = vertices.saturating_mul(32).saturating_add(triangles.saturating_mul(12));
    mesh.saturating_add(world_bytes(vertices, triangles, WorldExtras { texcoords: true, ..WorldExtras::default() }))
}

/// Refuse the built-in shapes of scene file `source` (triangles, as the
/// reader bounds them) when, as meshes and their world-space copy, they
/// would not fit in `budget`: checked before any shape is built. `largest`
/// names the object of the largest shape (`objects[0] "fine sphere"`) and
/// its triangles, for the message.
pub fn check_shapes(
    source: &std::path::Path,
    triangles: u64,
    largest: (&str, u64),
    budget: &MemoryBudget,
) -> Result<()> {
    // A built-in shape has about as many vertices as triangles, or fewer
    // (a sphere half as many).
    let bytes = shape_bytes(triangles, triangles);
    if bytes <= budget.bytes {
        return Ok(());
    }
    let (object, most) = largest;
    Err(Error::resource_limit(format!(
        "{}: the built-in shapes need {} ({triangles} triangles, as meshes and in world space; \
         the largest is {object} with {most}) but {}; lower their segments, rings or subdivisions",
        source.display(),
        format_bytes(bytes),
        budget.describe()
    )))
}

/// What the world-space copy holds besides positions and normals.
#[derive(Debug, Clone, Copy, Default)]
struct WorldExtras {
    colors: bool,
    texcoords: bool,
    /// Per-triangle and per-vertex tangents (with a flag a vertex while
    /// they are summed).
    tangents: bool,
}

fn world_bytes(vertices: u64, triangles: u64, extras: WorldExtras) -> u64 {
    // Positions, normals, the vertex's material (and its colour, its texture
    // coordinates, its tangent); a triangle's corners, material and object
    // (and its tangent); the scratch map of the largest mesh's first
    // materials while converting (at most one u32 a vertex).
    let if_ = |on: bool, bytes: u64| if on { bytes } else { 0 };
    let per_vertex = 12 + 12 + 4 + if_(extras.colors, 16) + if_(extras.texcoords, 8) + if_(extras.tangents, 12 + 1) + 4;
    let per_triangle = 12 + 4 + 4 + if_(extras.tangents, 12);
    vertices.saturating_mul(per_vertex).saturating_add(triangles.saturating_mul(per_triangle))
}

impl SceneNeeds {
    /// What preparing `scene` takes, its light table not yet counted
    /// (its rows are the distinct materials, known once the world-space
    /// geometry is built: see [`SceneNeeds::with_light_table`]).
    pub fn of(scene: &Scene) -> SceneNeeds {
        let mut seen: Vec<*const Mesh> = Vec::with_capacity(scene.objects.len());
        let mut needs = SceneNeeds::default();
        for object in &scene.objects {
            let mesh = &object.mesh;
            needs.vertices += mesh.positions.len() as u64;
            needs.triangles += mesh.triangles.len() as u64;
            let pointer = Arc::as_ptr(mesh);
            if !seen.contains(&pointer) {
                seen.push(pointer);
                needs.meshes += mesh_bytes(mesh);
            }
        }
        let extras = WorldExtras {
            colors: scene.objects.iter().any(|o| !o.mesh.colors.is_empty()),
            texcoords: scene.objects.iter().any(|o| !o.mesh.texcoords.is_empty()),
            // An upper bound: tangents are kept only for anisotropic materials.
            tangents: scene.objects.iter().any(|o| o.tangent.is_none() && !o.mesh.texcoords.is_empty()),
        };
        needs.world = world_bytes(needs.vertices, needs.triangles, extras);
        needs.clusters = bytes_of::<Option<crate::pipeline::cluster::TriangleCluster>>(
            needs.triangles.div_ceil(crate::pipeline::cluster::CLUSTER_TRIANGLES as u64) as usize,
        );
        needs.with_lights(&scene.lights)
    }

    /// These needs under `lights` instead: a column of the light table per
    /// light that is not ambient (the table itself not yet counted, as in
    /// [`SceneNeeds::of`]) and the shadow rays' hierarchy where any light
    /// casts shadows.
    pub fn with_lights(mut self, lights: &[crate::light::Light]) -> SceneNeeds {
        self.light_table_lights =
            lights.iter().filter(|l| !matches!(l, crate::light::Light::Ambient { .. })).count() as u64;
        (self.light_table_rows, self.light_table) = (0, 0);
        self.occluders = if lights.iter().any(|l| l.shadows()) {
            crate::shade::shadow::Occluders::bytes_for(self.triangles as usize)
        } else {
            0
        };
        self
    }

    /// These needs with the light table of `materials` distinct materials
    /// (a row each, a column per light that is not ambient).
    pub fn with_light_table(mut self, materials: usize) -> SceneNeeds {
        self.light_table_rows = materials as u64;
        self.light_table = self
            .light_table_rows
            .saturating_mul(self.light_table_lights)
            .saturating_mul(std::mem::size_of::<LightProducts>() as u64);
        self
    }

    /// The total, in bytes.
    pub fn total(&self) -> u64 {
        self.meshes
            .saturating_add(self.world)
            .saturating_add(self.clusters)
            .saturating_add(self.light_table)
            .saturating_add(self.occluders)
    }

    /// Refuse a scene that does not fit in `budget`.
    pub fn check(&self, budget: &MemoryBudget) -> Result<()> {
        let total = self.total();
        if total <= budget.bytes {
            return Ok(());
        }
        Err(Error::resource_limit(format!(
            "the scene needs {} to prepare ({}) but {}; use fewer or coarser meshes \
             (segments, rings, subdivisions), fewer lights or materials, or raise the budget (--max-memory, max_memory=)",
            format_bytes(total),
            join_parts(self.parts()),
            budget.describe()
        )))
    }

    fn parts(&self) -> Vec<(u64, String)> {
        let mut parts = Vec::new();
        part(&mut parts, "meshes", self.meshes + self.world + self.clusters, || {
            format!("{} triangles, {} vertices, with their world-space copy", self.triangles, self.vertices)
        });
        part(&mut parts, "light table", self.light_table, || {
            format!("{} materials x {} lights", self.light_table_rows, self.light_table_lights)
        });
        part(&mut parts, "shadow rays' hierarchy", self.occluders, || format!("{} triangles", self.triangles));
        parts
    }
}

/// The parts that make up at least 1 % of the total (the largest always),
/// largest first, as the message lists them.
fn join_parts(mut parts: Vec<(u64, String)>) -> String {
    let total: u64 = parts.iter().map(|(b, _)| b).sum();
    parts.sort_by_key(|p| std::cmp::Reverse(p.0));
    let kept: Vec<String> =
        parts.into_iter().enumerate().filter(|(i, (b, _))| *i == 0 || *b >= total / 100).map(|(_, (_, t))| t).collect();
    kept.join(", ")
}

/// Append "NAME SIZE for DETAIL" when `bytes` is not 0.
fn part(parts: &mut Vec<(u64, String)>, name: &str, bytes: u64, detail: impl FnOnce() -> String) {
    if bytes > 0 {
        let detail = detail();
        let mut text = format!("{name} {}", format_bytes(bytes));
        if !detail.is_empty() {
            let _ = write!(text, " for {detail}");
        }
        parts.push((bytes, text));
    }
}

/// What one view adds to its prepared scene: the frame, the AOVs, the
/// per-view geometry buffers and the tile scratch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewNeeds {
    /// The image.
    pub image: ImageSettings,
    /// The AOVs asked for.
    pub aovs: AovSet,
    /// The colour buffer.
    pub color: u64,
    /// The AOV buffers.
    pub aov_buffers: u64,
    /// Screen vertices, lit vertices or faces, set-up triangles and bins.
    pub geometry: u64,
    /// Tile scratch, one per thread.
    pub tiles: u64,
}

impl ViewNeeds {
    /// What rendering one view of `image` with `aovs` and `shading` takes,
    /// for a scene of `vertices` and `triangles`, on `threads` threads.
    ///
    /// The set-up triangles are counted as one per triangle, but no more
    /// than one per sample of the image (many more than that are far
    /// smaller than a sample, and setup drops those).
    pub fn of(
        image: &ImageSettings,
        shading: &ShadingSettings,
        aovs: AovSet,
        vertices: u64,
        triangles: u64,
        threads: usize,
    ) -> ViewNeeds {
        let pixels = u64::from(image.width) * u64::from(image.height);
        let samples = pixels * u64::from(image.samples * image.samples);
        let channels: u64 = aovs.iter().map(|a| a.channels() as u64).sum();
        let keep_terms = aovs.any_term();
        let sides = if shading.two_sided { 2 } else { 1 };
        let lit_item = 12 + if keep_terms { std::mem::size_of::<Terms>() as u64 } else { 0 };
        let lit = match shading.interpolation {
            Interpolation::Phong => 0,
            Interpolation::Gouraud => vertices * lit_item * sides + vertices.div_ceil(8) * sides,
            Interpolation::Flat => triangles * lit_item * sides,
        };
        let pieces = triangles.min(samples);
        let setup = pieces * (bytes_of::<SetupTriangle>(1) + bytes_of::<TileRect>(1) + 4);
        let tile_samples = u64::from(TILE_PIXELS * image.samples).pow(2);
        let per_sample = 4 + 4 + 12 + if keep_terms { std::mem::size_of::<Terms>() as u64 } else { 0 };
        ViewNeeds {
            image: *image,
            aovs,
            color: pixels * 16,
            aov_buffers: pixels * channels * 4,
            geometry: bytes_of::<ScreenVertex>(vertices as usize) + lit + setup,
            tiles: tile_samples * per_sample * threads.max(1) as u64,
        }
    }

    /// The total, in bytes.
    pub fn total(&self) -> u64 {
        self.color + self.aov_buffers + self.geometry + self.tiles
    }

    /// Refuse a render of this view of `scene` that does not fit in
    /// `budget`.
    pub fn check(&self, scene: &SceneNeeds, budget: &MemoryBudget) -> Result<()> {
        let total = self.total().saturating_add(scene.total());
        if total <= budget.bytes {
            return Ok(());
        }
        Err(Error::resource_limit(self.message(scene, total, budget)))
    }

    #[cold]
    fn message(&self, scene: &SceneNeeds, total: u64, budget: &MemoryBudget) -> String {
        let (w, h, s) = (self.image.width, self.image.height, self.image.samples);
        let mut parts = Vec::new();
        part(&mut parts, "colour", self.color, || format!("{w}x{h}"));
        part(&mut parts, "AOVs", self.aov_buffers, || self.aovs.iter().map(|a| a.name()).collect::<Vec<_>>().join(","));
        part(&mut parts, "tile scratch", self.tiles, || format!("{s}x{s} samples"));
        part(&mut parts, "per-view geometry", self.geometry, || format!("{} triangles", scene.triangles));
        parts.extend(scene.parts());
        format!(
            "the render needs {} ({}) but {}; lower the width, height, samples or AOVs, or raise the budget \
             (--max-memory, max_memory=)",
            format_bytes(total),
            join_parts(parts),
            budget.describe()
        )
    }
}

/// Resize `buffer` to `len` values of `fill`, reserving first so that a
/// failed allocation is an error naming `what`, not an abort.
pub fn try_resize<T: Clone>(buffer: &mut Vec<T>, len: usize, fill: T, what: &str) -> Result<()> {
    if len > buffer.len() {
        buffer.try_reserve_exact(len - buffer.len()).map_err(|_| out_of_memory(what, bytes_of::<T>(len)))?;
    }
    buffer.resize(len, fill);
    Ok(())
}

/// Reserve room for `additional` more values in `buffer`; see
/// [`try_resize`].
pub fn try_reserve<T>(buffer: &mut Vec<T>, additional: usize, what: &str) -> Result<()> {
    buffer
        .try_reserve_exact(additional)
        .map_err(|_| out_of_memory(what, bytes_of::<T>(buffer.len().saturating_add(additional))))
}

#[cold]
fn out_of_memory(what: &str, bytes: u64) -> Error {
    Error::resource_limit(format!(
        "could not allocate {} for the {what}: the machine is out of memory (or over ulimit -v); \
         lower the width, height, samples or AOVs, or use fewer triangles",
        format_bytes(bytes)
    ))
}

/// The far / near ratio of a perspective projection (infinite when the
/// matrix cannot tell near from far in f32); `None` for a parallel
/// projection, whose depth is linear.
pub fn depth_ratio(view: &CameraMatrices) -> Option<f64> {
    let m = view.clip_from_view.to_cols_array_2d().map(|c| c.map(f64::from));
    // Row r, column c is m[c][r]. Clip z/w = -1 at the near plane and +1
    // at the far plane, along the view axis (x = y = 0).
    let (zz, zw, wz, ww) = (m[2][2], m[3][2], m[2][3], m[3][3]);
    if wz == 0.0 {
        return None;
    }
    let near = -(zw + ww) / (zz + wz);
    let far = (ww - zw) / (zz - wz);
    let ratio = far / near;
    Some(if ratio.is_finite() && ratio > 0.0 { ratio } else { f64::INFINITY })
}

/// A warning for a view whose far / near ratio is above
/// [`MAX_DEPTH_RATIO`]: the depth test can no longer separate the scene's
/// surfaces. Front ends print it once per render call (not per view).
pub fn depth_warning(view: &CameraMatrices) -> Option<String> {
    let ratio = depth_ratio(view)?;
    (ratio > MAX_DEPTH_RATIO).then(|| {
        let ratio = if ratio.is_finite() { format!("{ratio:.1e}") } else { "unbounded".to_string() };
        format!(
            "the camera's far/near ratio is {ratio}, above {MAX_DEPTH_RATIO:.0e}: the depth buffer \
             cannot separate surfaces, so nearer ones may not hide farther ones; raise near or lower far"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;

    #[test]
    fn sizes_parse_as_bytes_or_binary_units() {
        let parse = |t: &str| MemoryBudget::parse(t).map(|b| b.bytes());
        assert_eq!(parse("1048576"), Ok(1 << 20));
        assert_eq!(parse("512M"), Ok(512 << 20));
        assert_eq!(parse("4G"), Ok(4 << 30));
        assert_eq!(parse("4GiB"), Ok(4 << 30));
        assert_eq!(parse("1.5g"), Ok(3 << 29));
        assert_eq!(parse("2k"), Ok(2048));
        assert_eq!(parse(" 1T "), Ok(1 << 40));
        for bad in ["", "M", "4X", "-1G", "1e3", "0", "1.5", "4 G B", "99999999999999999999T"] {
            assert!(parse(bad).is_err(), "{bad:?} parsed");
        }
        assert!(parse("4X").unwrap_err().contains("`4X` is not a size"));
    }

    #[test]
    fn the_machine_budget_is_seven_eighths_of_the_smallest_limit() {
        let b = MemoryBudget::from_limits(Some(16 * GIB), None, None);
        assert_eq!((b.bytes(), b.source()), (14 * GIB, BudgetSource::PhysicalMemory));
        let b = MemoryBudget::from_limits(Some(16 * GIB), Some(8 * GIB), Some(2 * GIB + 256 * MIB));
        assert_eq!((b.bytes(), b.source()), (7 * GIB / 4, BudgetSource::AddressSpaceLimit));
        let b = MemoryBudget::from_limits(Some(16 * GIB), Some(8 * GIB), None);
        assert_eq!((b.bytes(), b.source()), (7 * GIB, BudgetSource::CgroupLimit));
        assert_eq!(MemoryBudget::from_limits(None, None, None).bytes(), u64::MAX);
    }

    #[test]
    fn proc_files_are_read() {
        assert_eq!(meminfo_total("MemTotal:       24683768 kB\nMemFree: 1 kB\n"), Some(24683768 * 1024));
        let limits = "Limit                     Soft Limit           Hard Limit           Units\n\
                      Max address space         4294967296           unlimited            bytes\n";
        assert_eq!(limits_address_space(limits), Some(4 << 30));
        let unlimited = "Max address space         unlimited            unlimited            bytes\n";
        assert_eq!(limits_address_space(unlimited), None);
    }

    #[test]
    fn byte_counts_read_as_people_write_them() {
        assert_eq!(format_bytes(512), "512 B");
        assert_eq!(format_bytes(4 * GIB), "4 GiB");
        assert_eq!(format_bytes(6 * GIB + GIB / 10 + 1), "6.1 GiB");
        assert_eq!(format_bytes(1536 * KIB), "1.5 MiB");
    }

    /// The colour of 16384 x 16384 pixels is 16384^2 * 4 channels * 4
    /// bytes = 4 GiB; the depth AOV adds a quarter of that.
    #[test]
    fn the_frame_estimate_counts_colour_and_aovs() {
        let image = ImageSettings { width: 16384, height: 16384, samples: 2, ..ImageSettings::default() };
        let aovs = AovSet::NONE.with(crate::Aov::Depth);
        let view = ViewNeeds::of(&image, &ShadingSettings::default(), aovs, 0, 0, 1);
        assert_eq!(view.color, 4 * GIB);
        assert_eq!(view.aov_buffers, GIB);
        let err = view.check(&SceneNeeds::default(), &MemoryBudget::new(4 * GIB)).unwrap_err();
        let message = err.to_string();
        assert!(
            message.starts_with("the render needs 5 GiB (colour 4 GiB for 16384x16384, AOVs 1 GiB for depth"),
            "{message}"
        );
        assert!(message.contains("but the budget is 4 GiB; lower the width"), "{message}");
        assert!(view.check(&SceneNeeds::default(), &MemoryBudget::new(6 * GIB)).is_ok());
    }

    /// Each vertex is 32 bytes (position, normal, texture coordinate) and
    /// each triangle 12 (three u32 corners); three objects sharing one mesh
    /// hold it once.
    #[test]
    fn the_scene_estimate_counts_each_shared_mesh_once() {
        let sphere = Arc::new(crate::mesh::shapes::uv_sphere(1.0, 16, 8));
        let (v, t) = (sphere.positions.len() as u64, sphere.triangles.len() as u64);
        assert_eq!(mesh_bytes(&sphere), 32 * v + 12 * t);
        let mut scene = Scene::default();
        for _ in 0..3 {
            let material = crate::Material::default();
            scene.objects.push(crate::Object::new("s", Arc::clone(&sphere), material, glam::Mat4::IDENTITY));
        }
        let needs = SceneNeeds::of(&scene);
        assert_eq!(needs.meshes, 32 * v + 12 * t);
        assert_eq!((needs.vertices, needs.triangles), (3 * v, 3 * t));
        assert!(needs.check(&MemoryBudget::new(needs.total())).is_ok());
        let message = needs.check(&MemoryBudget::new(needs.total() - 1)).unwrap_err().to_string();
        assert!(message.contains(&format!("{} triangles", 3 * t)), "{message}");
    }

    /// The light table has a row per distinct material and a column per
    /// light that is not ambient, 36 bytes each (three RGB products): two
    /// cubes of different materials under 1000 point lights and an
    /// ambient one need 2 x 1000 x 36 = 72000 bytes; two of the same
    /// material half that.
    #[test]
    fn the_light_table_is_counted_by_distinct_materials() {
        use crate::light::{Light, PointLight};
        let cube = Arc::new(crate::mesh::shapes::cube(1.0));
        let mut scene = Scene::default();
        for preset in ["brass", "jade"] {
            let material = crate::Material::preset(preset).unwrap();
            scene.objects.push(crate::Object::new("c", Arc::clone(&cube), material, glam::Mat4::IDENTITY));
        }
        scene.lights.push(Light::Ambient { color: glam::Vec3::splat(0.1) });
        for i in 0..1000 {
            let position = glam::Vec3::new(i as f32, 3.0, 0.0);
            scene.lights.push(Light::Point(PointLight {
                shadows: false,
                position,
                attenuation: Default::default(),
                color: Default::default(),
                range: None,
            }));
        }
        let geometry = SceneNeeds::of(&scene).total();
        assert!(crate::PreparedScene::with_budget(&scene, &MemoryBudget::new(geometry + 72000)).is_ok());
        let message =
            crate::PreparedScene::with_budget(&scene, &MemoryBudget::new(geometry + 71999)).unwrap_err().to_string();
        assert!(message.contains("light table 70.3 KiB for 2 materials x 1000 lights"), "{message}");
        scene.objects[1].materials = scene.objects[0].materials.clone();
        assert!(crate::PreparedScene::with_budget(&scene, &MemoryBudget::new(geometry + 36000)).is_ok());
    }

    /// gluPerspective's matrix has far / near exactly recoverable:
    /// 100 / 0.1 = 1000; near = 1e-30 leaves A = -(f + n) / (f - n) = -1 in
    /// f32, so the far plane is at infinity.
    #[test]
    fn the_depth_ratio_comes_from_the_projection() {
        let mut camera = Camera::default();
        let ratio = depth_ratio(&CameraMatrices::new(&camera, 4, 3)).unwrap();
        assert!((ratio - 1000.0).abs() < 1e-2, "{ratio}");
        assert!(depth_warning(&CameraMatrices::new(&camera, 4, 3)).is_none());
        camera.near = 1e-30;
        let warning = depth_warning(&CameraMatrices::new(&camera, 4, 3)).unwrap();
        assert!(warning.contains("far/near ratio is unbounded"), "{warning}");
        // 1e4 / 1e-3 = 1e7: A = -(1 + 1e-7) / (1 - 1e-7) is within an f32
        // step (1.2e-7) of -1, so the ratio read back is only near 1e7.
        camera.near = 1e-3;
        camera.far = 1e4;
        let ratio = depth_ratio(&CameraMatrices::new(&camera, 4, 3)).unwrap();
        assert!((5e6..2e7).contains(&ratio), "{ratio}");
        assert!(depth_warning(&CameraMatrices::new(&camera, 4, 3)).unwrap().contains("e6, above 1e6"));
        // 1e3 / 1e-2 = 1e5: no warning.
        camera.near = 1e-2;
        camera.far = 1e3;
        assert!(depth_warning(&CameraMatrices::new(&camera, 4, 3)).is_none());
        camera.projection = crate::Projection::Orthographic { height: 2.0 };
        assert_eq!(depth_ratio(&CameraMatrices::new(&camera, 4, 3)), None);
    }
}
