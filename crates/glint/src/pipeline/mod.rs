//! The rendering pipeline: scene -> transform/clip -> raster -> shade -> resolve.
//!
//! | stage | module | runs |
//! | --- | --- | --- |
//! | object to world space | [`vertex::WorldGeometry`] | once per scene |
//! | world to clip space and the sample grid | [`raster::Viewport::project_eight`] | per view, parallel over vertices |
//! | Gouraud/flat lighting | [`vertex::VertexOutputs`] | per view, parallel over vertices |
//! | culling of whole clusters facing away | [`cluster`] | per view, parallel over triangles |
//! | clipping | [`clip`] | per view, parallel over triangles |
//! | setup, culling, binning | [`raster::Viewport::setup`], [`raster::TileBins`] | per view |
//! | visibility (z-buffer) | [`raster::VisibilityBuffer`] | per tile |
//! | shading of visible samples | [`fragment`] and [`crate::shade`] | per tile |
//! | box filter, encoding, AOVs | [`resolve`] | per tile |
//! | outlines (`[image] outline`) | [`outline`] | per frame, parallel over rows |
//!
//! Tiles are grouped in bands (rows of tiles) that run in parallel on rayon's
//! current thread pool; the result is the same for any number of threads.
//! Every per-frame parallel stage runs its items through
//! [`queue::for_each_claimed`].

// The stages are internals, public only for the benches and tests: not API
// (hidden from the docs), so that a redesign breaks no user.
#[doc(hidden)]
pub mod clip;
#[doc(hidden)]
pub mod cluster;
#[doc(hidden)]
pub mod fragment;
#[doc(hidden)]
pub mod outline;
#[doc(hidden)]
pub mod queue;
#[doc(hidden)]
pub mod raster;
#[doc(hidden)]
pub mod resolve;
#[doc(hidden)]
pub mod vertex;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use glam::{Mat4, Vec3, Vec4};

use crate::budget::{try_resize, MemoryBudget, SceneNeeds, ViewNeeds};
use crate::camera::CameraMatrices;
use crate::error::{Error, Result};
use crate::frame::{Aov, AovBuffer, AovSet, Frame, RenderStats, StageTimes};
use crate::light::Light;
use crate::scene::{Cull, ImageSettings, Interpolation, Scene, ShadingSettings};
use crate::shade::{LightSet, MaterialLightTable};
use crate::wide::isa::{kernel, Isa};
use crate::wide::Lanes;

use crate::shade::Viewer;
use clip::{clip_triangle, ClipResult};
use cluster::{ClusterBounds, ClusterCull, CLUSTER_TRIANGLES};
use fragment::ShadeContext;
use raster::{Rejected, ScreenVertex, SetupList, SetupTriangle, TileBins, TileRect, Viewport, RUN_BITS, TILE_PIXELS};
use resolve::{render_band, Band, TileScratch, TileScratchPool};
use vertex::{NeededVertices, VertexOutputs, WorldGeometry};

/// Vertices projected per parallel task.
const PROJECT_CHUNK: usize = 4096;

/// A world position in clip space. The one place this is computed: the
/// projection of every vertex and the corners of the triangles that are
/// clipped must agree to the bit, so that the vertices they share snap
/// alike.
///
/// The sum is written out, column by coordinate added left to right, so
/// that [`clip_positions_eight`] can repeat it lane by lane whatever glam's
/// backend does (w = 1: the last column is added as it is).
#[inline(always)]
fn clip_position(clip_from_world: Mat4, p: Vec3) -> Vec4 {
    let m = clip_from_world;
    m.x_axis * p.x + m.y_axis * p.y + m.z_axis * p.z + m.w_axis
}

/// [`clip_position`] of eight points, coordinate by coordinate (`[x, y, z,
/// w]`, lane `i` point `i`): the same operations in the same order, so the
/// same bits.
#[inline(always)]
fn clip_positions_eight<I: Isa>(clip_from_world: Mat4, p: &[Vec3; 8]) -> [I::F8; 4] {
    let [x, y, z] = I::deinterleave3(bytemuck::cast_ref(p));
    let cols = clip_from_world.to_cols_array_2d();
    let c = kernel(
        #[inline(always)]
        |k: usize, r: usize| I::F8::splat(cols[k][r]),
    );
    let row = kernel(
        #[inline(always)]
        |r: usize| c(0, r) * x + c(1, r) * y + c(2, r) * z + c(3, r),
    );
    [row(0), row(1), row(2), row(3)]
}

/// The largest image edge, in pixels ([`crate::scene::MAX_IMAGE_SIZE`]).
pub const MAX_IMAGE_SIZE: u32 = crate::scene::MAX_IMAGE_SIZE;

/// Per-render choices that are not part of the scene.
#[derive(Debug, Clone, Copy, Default)]
pub struct RenderOptions {
    /// Which AOV buffers to compute besides the colour.
    pub aovs: AovSet,
    /// The memory the render may use (its prepared scene included); a
    /// render that would need more is refused with
    /// [`Error::resource_limit`]. The default is most of the machine's
    /// memory ([`MemoryBudget::machine`]).
    pub budget: MemoryBudget,
}

impl RenderOptions {
    /// Options asking for `aovs`, with the default budget.
    pub fn with_aovs(aovs: AovSet) -> RenderOptions {
        RenderOptions { aovs, ..RenderOptions::default() }
    }
}

/// A scene validated and moved to world space once, ready to be rendered
/// from any number of views.
#[derive(Debug, Clone)]
pub struct PreparedScene {
    world: WorldGeometry,
    lights: LightSet,
    /// `lights` without their occluders, for Gouraud and flat renders
    /// (which are unshadowed, see [`crate::Scene::unshadowed_reason`]);
    /// `None` when no light casts shadows.
    unshadowed: Option<LightSet>,
    products: MaterialLightTable,
    clusters: ClusterBounds,
    /// What the scene takes (see [`crate::budget`]); every render adds
    /// its view's needs to it.
    needs: SceneNeeds,
    scratch: Scratch,
}

/// The per-view buffers of the vertex, setup and binning stages, kept
/// between renders: views in a row reuse them instead of allocating (and
/// page-faulting) some 100 MB per view at a million triangles. A render
/// that finds them taken (another thread rendering the same scene) makes
/// its own. Clones start empty.
#[derive(Debug, Default)]
struct Scratch(std::sync::Mutex<Option<Box<Buffers>>>);

impl Clone for Scratch {
    fn clone(&self) -> Scratch {
        Scratch::default()
    }
}

impl Scratch {
    fn take(&self) -> Box<Buffers> {
        self.0.try_lock().ok().and_then(|mut b| b.take()).unwrap_or_default()
    }

    fn put(&self, buffers: Box<Buffers>) {
        if let Ok(mut b) = self.0.try_lock() {
            *b = Some(buffers);
        }
    }
}

#[derive(Debug, Default)]
struct Buffers {
    vertex: VertexOutputs,
    needed: NeededVertices,
    screen: Vec<ScreenVertex>,
    triangles: Vec<Vec<SetupTriangle>>,
    rects: Vec<Vec<TileRect>>,
    bins: TileBins,
    tiles: Vec<TileScratch>,
}

/// Check the image settings ([`ImageSettings::validate`]); errors name the
/// field (`image.width`).
pub fn validate_image(image: &ImageSettings) -> Result<()> {
    image.validate().map_err(|e| e.under("image"))
}

fn validate_view(view: &CameraMatrices) -> Result<()> {
    if !view.view_from_world.is_finite() || !view.clip_from_view.is_finite() {
        return Err(Error::field(
            "camera",
            "the view or projection matrix is not finite (eye == target, or up parallel to the view direction?)",
        ));
    }
    Ok(())
}

/// Where [`setup_chunk`] puts the pieces of one triangle, and what it
/// remembers of those it rejects. A method rather than a closure so that
/// it is always inlined (measured: an out-of-line closure taking the
/// 96-byte result by value cost a fifth of the setup stage).
struct SetupSink<'a> {
    out: &'a mut Vec<SetupTriangle>,
    rects: &'a mut Vec<TileRect>,
    needed: Option<(&'a NeededVertices, bool)>,
    tile_samples: u32,
    /// The original triangle's vertices.
    corners: [u32; 3],
    /// The most telling reason a piece was rejected: culled over degenerate
    /// over off screen.
    reason: Rejected,
    /// Pieces too small to cover a sample: they went through setup and
    /// count as rasterized (drawing nothing).
    uncovered: usize,
}

impl SetupSink<'_> {
    #[inline(always)]
    fn take(&mut self, piece: std::result::Result<SetupTriangle, Rejected>) {
        match piece {
            Ok(s) => {
                if let Some((needed, two_sided)) = self.needed {
                    needed.mark(self.corners, two_sided && !s.front);
                }
                self.rects.push(TileBins::tile_rect(s.bounds, self.tile_samples));
                self.out.push(s);
            }
            Err(Rejected::Uncovered) => self.uncovered += 1,
            Err(e) => {
                if e == Rejected::Culled || (e == Rejected::Degenerate && self.reason == Rejected::Offscreen) {
                    self.reason = e;
                }
            }
        }
    }
}

/// Clipping and setup of a run of triangles: the setup triangles in order
/// into `out` and the tiles each overlaps (of `tile_samples`) into `rects`,
/// both cleared first; returns what happened to the others.
/// Runs in `isa`'s instructions.
#[allow(clippy::too_many_arguments)]
fn setup_chunk<I: Isa>(
    isa: I,
    out: &mut Vec<SetupTriangle>,
    rects: &mut Vec<TileRect>,
    world: &WorldGeometry,
    clip_from_world: Mat4,
    screen: &[ScreenVertex],
    first: usize,
    count: usize,
    viewport: Viewport,
    cull: Cull,
    tile_samples: u32,
    needed: Option<(&NeededVertices, bool)>,
    skip: Option<(&ClusterBounds, ClusterCull)>,
) -> RenderStats {
    isa.run(
        #[inline(always)]
        || {
            setup_chunk_in(
                out,
                rects,
                world,
                clip_from_world,
                screen,
                first,
                count,
                viewport,
                cull,
                tile_samples,
                needed,
                skip,
            )
        },
    )
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn setup_chunk_in(
    out: &mut Vec<SetupTriangle>,
    rects: &mut Vec<TileRect>,
    world: &WorldGeometry,
    clip_from_world: Mat4,
    screen: &[ScreenVertex],
    first: usize,
    count: usize,
    viewport: Viewport,
    cull: Cull,
    tile_samples: u32,
    needed: Option<(&NeededVertices, bool)>,
    skip: Option<(&ClusterBounds, ClusterCull)>,
) -> RenderStats {
    let keep_front = cull != Cull::Front;
    let keep_back = cull != Cull::Back;
    out.clear();
    rects.clear();
    let mut stats = RenderStats { triangles: count, ..RenderStats::default() };
    let mut sink =
        SetupSink { out, rects, needed, tile_samples, corners: [0; 3], reason: Rejected::Offscreen, uncovered: 0 };
    let end = first + count;
    // `first` starts a cluster: chunks are whole clusters.
    for cluster_start in (first..end).step_by(CLUSTER_TRIANGLES) {
        let cluster_end = (cluster_start + CLUSTER_TRIANGLES).min(end);
        if let Some((bounds, test)) = skip {
            if bounds.get(cluster_start / CLUSTER_TRIANGLES).is_some_and(|c| test.culls(c)) {
                stats.culled += cluster_end - cluster_start;
                continue;
            }
        }
        for t in cluster_start..cluster_end {
            setup_one(&mut sink, &mut stats, world, clip_from_world, screen, t, viewport, keep_front, keep_back);
        }
    }
    stats
}

/// Clip and set up triangle `t` into `sink`, counting what became of it.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn setup_one(
    sink: &mut SetupSink<'_>,
    stats: &mut RenderStats,
    world: &WorldGeometry,
    clip_from_world: Mat4,
    screen: &[ScreenVertex],
    t: usize,
    viewport: Viewport,
    keep_front: bool,
    keep_back: bool,
) {
    let corners = world.triangles[t];
    let before = sink.out.len();
    sink.corners = corners;
    sink.reason = Rejected::Offscreen;
    sink.uncovered = 0;
    let (a, b, c) = (&screen[corners[0] as usize], &screen[corners[1] as usize], &screen[corners[2] as usize]);
    // Trivial accept and reject by the corners' outcodes, as
    // `clip_triangle` decides; only triangles crossing a plane are cut.
    if a.outcode | b.outcode | c.outcode == 0 {
        sink.take(viewport.setup_projected([a, b, c], [Vec3::X, Vec3::Y, Vec3::Z], t as u32, keep_front, keep_back));
    } else if a.outcode & b.outcode & c.outcode != 0 {
    } else {
        match clip_triangle(corners.map(|i| clip_position(clip_from_world, world.positions[i as usize]))) {
            ClipResult::Inside | ClipResult::Outside => {}
            ClipResult::Clipped(poly) => {
                let v = &poly.vertices;
                for k in 1..poly.len - 1 {
                    sink.take(viewport.setup([&v[0], &v[k], &v[k + 1]], t as u32, keep_front, keep_back));
                }
            }
        }
    }
    let pieces = sink.out.len() - before + sink.uncovered;
    if pieces > 0 {
        stats.rasterized += pieces;
    } else {
        match sink.reason {
            Rejected::Culled => stats.culled += 1,
            Rejected::Degenerate => stats.degenerate += 1,
            Rejected::Offscreen | Rejected::Uncovered => stats.outside += 1,
        }
    }
}

/// The parts of a prepared scene that its lights make, over `world`:
/// `lights` validated, their shadow hierarchy (within `budget` already:
/// `needs` counts it and was checked), the light table (held to `budget`
/// here, its rows the distinct materials the world uses) and the copy
/// without occluders for Gouraud and flat renders; and `needs` with the
/// table counted.
fn light_parts(
    world: &WorldGeometry,
    lights: &[Light],
    needs: SceneNeeds,
    budget: &MemoryBudget,
) -> Result<(LightSet, Option<LightSet>, MaterialLightTable, SceneNeeds)> {
    let mut set = LightSet::new(lights)?;
    set.cast_shadows_on(&world.positions, &world.triangles);
    let needs = needs.with_light_table(world.materials.len());
    needs.check(budget)?;
    let products = MaterialLightTable::new(&world.materials, &set);
    let unshadowed = set.occluders.is_some().then(|| LightSet { occluders: None, ..set.clone() });
    Ok((set, unshadowed, products, needs))
}

impl PreparedScene {
    /// Validate the scene's objects and lights and move the geometry to
    /// world space, within the default memory budget
    /// ([`MemoryBudget::machine`]).
    pub fn new(scene: &Scene) -> Result<PreparedScene> {
        PreparedScene::with_budget(scene, &MemoryBudget::default())
    }

    /// [`PreparedScene::new`] within `budget`: a scene whose world-space
    /// copy and cluster bounds (with its meshes) would need more is refused
    /// with [`Error::resource_limit`] before they are allocated, and one
    /// whose light table would need more before the table is.
    pub fn with_budget(scene: &Scene, budget: &MemoryBudget) -> Result<PreparedScene> {
        let needs = SceneNeeds::of(scene);
        needs.check(budget)?;
        let world = WorldGeometry::new(scene)?;
        let (lights, unshadowed, products, needs) = light_parts(&world, &scene.lights, needs, budget)?;
        let clusters = ClusterBounds::new(&world.positions, &world.triangles);
        Ok(PreparedScene { world, lights, unshadowed, products, clusters, needs, scratch: Scratch::default() })
    }

    /// The same geometry under `lights` instead (validated, and held to
    /// `budget`, as [`PreparedScene::with_budget`] holds a scene's): many
    /// views of one object, each lit its own way, prepare the geometry
    /// once. Its light table and shadow hierarchy are built again.
    pub fn relight(&mut self, lights: &[Light], budget: &MemoryBudget) -> Result<()> {
        let needs = self.needs.with_lights(lights);
        needs.check(budget)?;
        (self.lights, self.unshadowed, self.products, self.needs) = light_parts(&self.world, lights, needs, budget)?;
        Ok(())
    }

    /// What the scene takes in memory.
    pub fn needs(&self) -> &SceneNeeds {
        &self.needs
    }

    /// The world-space geometry.
    pub fn world(&self) -> &WorldGeometry {
        &self.world
    }

    /// The validated lights.
    pub fn lights(&self) -> &LightSet {
        &self.lights
    }

    /// Render one view.
    pub fn render(
        &self,
        view: &CameraMatrices,
        image: &ImageSettings,
        shading: &ShadingSettings,
        options: &RenderOptions,
    ) -> Result<Frame> {
        let mut frame = Frame::empty();
        self.render_into(view, image, shading, options, &mut frame)?;
        Ok(frame)
    }

    /// Render one view into `frame`, reusing its buffers when they already
    /// have the right sizes (many views in a row allocate nothing per view
    /// for the picture itself). Returns how long each stage took.
    pub fn render_into(
        &self,
        view: &CameraMatrices,
        image: &ImageSettings,
        shading: &ShadingSettings,
        options: &RenderOptions,
        frame: &mut Frame,
    ) -> Result<StageTimes> {
        // Called from outside a rayon pool (the global pool, from the main
        // thread), each parallel stage below would hand its work over and
        // wait for it on a condition variable, a sleep and a wake-up per
        // stage: 0.17 ms a frame at 10k triangles. On a worker the stages
        // run without handing over, so the whole frame goes there at once.
        if rayon::current_thread_index().is_none() {
            return rayon::scope(|_| self.render_into(view, image, shading, options, frame));
        }
        // The instruction set, chosen once per frame: every stage below
        // runs in it.
        crate::with_isa!(|isa| self.render_view(isa, view, image, shading, options, frame))
    }

    /// [`PreparedScene::render_into`] in the instructions of `isa`.
    fn render_view<I: Isa>(
        &self,
        isa: I,
        view: &CameraMatrices,
        image: &ImageSettings,
        shading: &ShadingSettings,
        options: &RenderOptions,
        frame: &mut Frame,
    ) -> Result<StageTimes> {
        let mut clock = Instant::now();
        let mut lap = || {
            let now = Instant::now();
            std::mem::replace(&mut clock, now).elapsed()
        };
        let mut times = StageTimes::default();
        validate_image(image)?;
        validate_view(view)?;
        let world = &self.world;
        let (vertices, triangles) = (world.positions.len() as u64, world.triangles.len() as u64);
        let threads = rayon::current_num_threads();
        // The outline pass reads the depth and normal AOVs (which leave the
        // colour as it is); those not asked for are dropped after it.
        let aov_set = match image.outline {
            Some(_) => options.aovs.with(Aov::Depth).with(Aov::Normal),
            None => options.aovs,
        };
        ViewNeeds::of(image, shading, aov_set, vertices, triangles, threads).check(&self.needs, &options.budget)?;
        let viewer = if shading.local_viewer { Viewer::Local(view.eye()) } else { Viewer::Infinite(view.backward()) };
        let keep_terms = aov_set.any_term();

        let mut buffers = self.scratch.take();
        let mut vertex = std::mem::take(&mut buffers.vertex);

        // Transform, clip, set up and cull, in parallel chunks kept in order.
        let viewport = Viewport { width: image.width * image.samples, height: image.height * image.samples };
        // Each run of CHUNK triangles makes at most 7 pieces per triangle.
        const _: () = assert!(7 * CHUNK < 1 << RUN_BITS);
        // Transform and project every vertex once; triangles that need no
        // clipping use these. Clip-space positions are not kept: the few
        // triangles that are clipped transform their corners again
        // (`clip_position`, so their shared vertices snap alike).
        let clip_from_world = view.clip_from_world();
        let to_clip = |p: &Vec3| clip_position(clip_from_world, *p);
        let screen = &mut buffers.screen;
        if let Err(err) = try_resize(screen, world.positions.len(), ScreenVertex::default(), "screen vertices") {
            buffers.vertex = vertex;
            self.scratch.put(buffers);
            return Err(err);
        }
        let mut chunks: Vec<_> = screen.chunks_mut(PROJECT_CHUNK).zip(world.positions.chunks(PROJECT_CHUNK)).collect();
        queue::for_each_claimed(&mut chunks, |(out, world)| {
            isa.run(
                #[inline(always)]
                || {
                    let eights = world.chunks_exact(8);
                    let rest = eights.remainder();
                    let (out_eights, out_rest) = out.split_at_mut(world.len() - rest.len());
                    for (o, p) in out_eights.chunks_exact_mut(8).zip(eights) {
                        let clip = clip_positions_eight::<I>(clip_from_world, p.try_into().expect("eight points"));
                        o.copy_from_slice(&viewport.project_eight_in(isa, clip));
                    }
                    for (o, p) in out_rest.iter_mut().zip(rest) {
                        *o = viewport.project(to_clip(p));
                    }
                },
            )
        });
        const CHUNK: usize = 4096;
        let n = world.triangles.len();
        let tile_samples = TILE_PIXELS * image.samples;
        let (mut runs, rects) = (std::mem::take(&mut buffers.triangles), &mut buffers.rects);
        runs.resize_with(n.div_ceil(CHUNK), Vec::new);
        rects.resize_with(n.div_ceil(CHUNK), Vec::new);
        // Gouraud lights only the vertices that set-up triangles use (half
        // of a closed mesh's, with back faces culled): setup marks them.
        let gouraud = shading.interpolation == Interpolation::Gouraud;
        let needed = &mut buffers.needed;
        needed.reset(if gouraud { world.positions.len() } else { 0 }, shading.two_sided);
        let needed = gouraud.then_some((&*needed, shading.two_sided));
        let skip = ClusterCull::new(clip_from_world, viewport, shading.cull).map(|test| (&self.clusters, test));
        let mut chunks: Vec<_> = runs
            .iter_mut()
            .zip(rects.iter_mut())
            .enumerate()
            .map(|(c, (out, rects))| (c, out, rects, RenderStats::default()))
            .collect();
        queue::for_each_claimed(&mut chunks, |(c, out, rects, stats)| {
            let first = *c * CHUNK;
            let count = CHUNK.min(n - first);
            // Pushed to as local vectors: their headers sit next to the
            // neighbouring runs', which another thread is pushing to.
            let (mut local_out, mut local_rects) = (std::mem::take(*out), std::mem::take(*rects));
            *stats = setup_chunk(
                isa,
                &mut local_out,
                &mut local_rects,
                world,
                clip_from_world,
                screen,
                first,
                count,
                viewport,
                shading.cull,
                tile_samples,
                needed,
                skip,
            );
            (**out, **rects) = (local_out, local_rects);
        });
        let mut stats = RenderStats::default();
        for (_, _, _, s) in chunks {
            stats.triangles += s.triangles;
            stats.outside += s.outside;
            stats.culled += s.culled;
            stats.degenerate += s.degenerate;
            stats.rasterized += s.rasterized;
        }
        let triangles = SetupList::new(runs);
        times.setup = lap();

        // Shadows are per sample: Phong only.
        let lights = match (shading.interpolation, &self.unshadowed) {
            (Interpolation::Phong, _) | (_, None) => &self.lights,
            (_, Some(unshadowed)) => unshadowed,
        };
        // Light the vertices (Gouraud) or faces (flat).
        vertex.light(
            isa,
            world,
            lights,
            &self.products,
            shading.interpolation,
            shading.model,
            viewer,
            shading.two_sided,
            keep_terms,
            needed.map(|(n, _)| n),
        );
        times.vertex = lap();

        // Bin, then rasterize, shade and resolve bands of tiles in parallel.
        let mut bins = std::mem::take(&mut buffers.bins);
        bins.rebuild(&buffers.rects, viewport, tile_samples);
        times.binning = lap();
        let (w, h) = (image.width as usize, image.height as usize);
        // Every pixel is written below, so reused buffers need no clearing.
        let mut color = std::mem::take(&mut frame.color);
        let mut old_aovs = std::mem::take(&mut frame.aovs);
        let aovs = try_resize(&mut color, w * h * 4, 0.0, "colour buffer").and_then(|()| {
            aov_set
                .iter()
                .map(|aov| {
                    let reused = old_aovs.iter_mut().find(|b| b.aov == aov).map(|b| std::mem::take(&mut b.data));
                    let mut data = reused.unwrap_or_default();
                    try_resize(&mut data, w * h * aov.channels(), 0.0, &format!("{} AOV", aov.name()))?;
                    Ok(AovBuffer { aov, data })
                })
                .collect::<Result<Vec<AovBuffer>>>()
        });
        let mut aovs = match aovs {
            Ok(aovs) => aovs,
            Err(err) => {
                buffers.vertex = vertex;
                buffers.triangles = triangles.into_runs();
                buffers.bins = bins;
                self.scratch.put(buffers);
                return Err(err);
            }
        };
        let band_rows = TILE_PIXELS as usize;
        let mut bands: Vec<Band<'_>> = color
            .chunks_mut(band_rows * w * 4)
            .enumerate()
            .map(|(row, color)| Band { row: row as u32, color, aovs: Vec::with_capacity(aovs.len()) })
            .collect();
        for buffer in aovs.iter_mut() {
            let aov: Aov = buffer.aov;
            for (band, data) in bands.iter_mut().zip(buffer.data.chunks_mut(band_rows * w * aov.channels())) {
                band.aovs.push((aov, data));
            }
        }
        let ctx = ShadeContext {
            world,
            vertex: &vertex,
            lights,
            products: &self.products,
            shading: *shading,
            viewer,
            depth_row: -view.view_from_world.row(2),
            keep_terms,
        };
        let pool = TileScratchPool::new(std::mem::take(&mut buffers.tiles));
        let covered_pixels = AtomicUsize::new(0);
        queue::for_each_claimed(&mut bands, |band| {
            let covered = render_band(isa, &ctx, &triangles, &bins, image, band, &pool);
            covered_pixels.fetch_add(covered, Ordering::Relaxed);
        });
        stats.covered_pixels = covered_pixels.into_inner();
        buffers.tiles = pool.into_inner().unwrap_or_default();
        drop(bands);
        times.tiles = lap();
        buffers.vertex = vertex;
        buffers.triangles = triangles.into_runs();
        buffers.bins = bins;
        self.scratch.put(buffers);

        if let Some(outline) = &image.outline {
            let of = |aov: Aov| aovs.iter().find(|b| b.aov == aov).map(|b| &b.data[..]).unwrap_or_default();
            outline::apply(outline, image.output, w, of(Aov::Depth), of(Aov::Normal), &mut color);
            aovs.retain(|b| options.aovs.contains(b.aov));
        }
        *frame = Frame { width: image.width, height: image.height, color, aovs, stats };
        Ok(times)
    }
}

/// Render `scene` through its own camera.
pub fn render(scene: &Scene, options: &RenderOptions) -> Result<Frame> {
    let prepared = PreparedScene::with_budget(scene, &options.budget)?;
    // A zero-sized image gives a non-finite aspect here; `render_into`
    // checks the image first and names the field.
    let view = CameraMatrices::new(&scene.camera, scene.image.width, scene.image.height);
    prepared.render(&view, &scene.image, &scene.shading, options)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Brdf;
    use crate::scene::Interpolation;

    /// Eight points transformed at once are the bits of one at a time, and
    /// of glam's own `Mat4 * Vec4` (whose order `clip_position` repeats).
    #[test]
    fn clip_positions_of_eight_points_match_one_at_a_time() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32 * 8.0 - 4.0
        };
        for _ in 0..200 {
            let m = Mat4::from_cols_array(&std::array::from_fn(|_| next()));
            let points: [Vec3; 8] = std::array::from_fn(|_| Vec3::new(next(), next(), next()) * 100.0);
            let lanes = clip_positions_eight::<crate::wide::isa::Baseline>(m, &points).map(|c| c.to_array());
            for (i, &p) in points.iter().enumerate() {
                let one = clip_position(m, p);
                assert_eq!(one.to_array().map(f32::to_bits), (m * p.extend(1.0)).to_array().map(f32::to_bits));
                assert_eq!(one.to_array().map(f32::to_bits), [0, 1, 2, 3].map(|k| lanes[k][i].to_bits()), "{p}");
            }
        }
    }

    /// Asking for AOVs (the term AOVs take another shading path, and
    /// Gouraud without them blends its colours while rasterizing, drawn-over
    /// samples included) leaves the colour exactly as it is without them,
    /// for every interpolation, with back faces drawn (the teapot's show
    /// through its spout, and are drawn over by the faces in front) and
    /// culled.
    #[test]
    fn aovs_do_not_change_the_colour() {
        let mut scene = crate::scene::demo();
        scene.image.width = 160;
        scene.image.height = 120;
        // One sample a pixel: without AOVs, the one-pass path.
        scene.image.samples = 1;
        for interpolation in [Interpolation::Gouraud, Interpolation::Phong, Interpolation::Flat] {
            for (cull, two_sided) in [(Cull::Back, false), (Cull::None, true), (Cull::None, false)] {
                scene.shading = ShadingSettings { interpolation, cull, two_sided, ..scene.shading };
                let plain = render(&scene, &RenderOptions::with_aovs(AovSet::NONE)).unwrap();
                let with_aovs = render(&scene, &RenderOptions::with_aovs(AovSet::ALL)).unwrap();
                assert!(plain.stats.covered_pixels > 1000);
                assert!(
                    plain.color == with_aovs.color,
                    "{interpolation:?}, {cull:?}, two-sided {two_sided}: the colour depends on the AOVs asked for"
                );
            }
        }
    }

    /// Views in a row through one `PreparedScene` (reusing its buffers, and
    /// one frame's) give the same frames, bit for bit, as fresh renders, for
    /// every interpolation, with and without terms and two-sided lighting.
    #[test]
    fn reused_buffers_give_the_same_frames_as_fresh_renders() {
        // The demo teapot, without culling, so back faces show through its
        // open spout and two-sided lighting matters.
        let mut scene = crate::scene::demo();
        scene.shading.cull = Cull::None;
        let prepared = PreparedScene::new(&scene).unwrap();
        let mut frame = Frame::empty();
        let mut settings = Vec::new();
        for interpolation in [Interpolation::Gouraud, Interpolation::Phong, Interpolation::Flat] {
            for two_sided in [true, false] {
                for aovs in [AovSet::ALL, AovSet::NONE] {
                    settings.push((interpolation, two_sided, aovs));
                }
            }
        }
        for (k, &(interpolation, two_sided, aovs)) in settings.iter().chain(settings.iter().rev()).enumerate() {
            let shading = ShadingSettings { interpolation, two_sided, model: Brdf::BlinnPhong, ..scene.shading };
            let mut image = scene.image;
            // A different size every other view, so buffers shrink and grow.
            image.width = if k % 2 == 0 { 96 } else { 64 };
            image.height = 72;
            image.samples = if k % 3 == 0 { 2 } else { 1 };
            let mut camera = scene.camera;
            camera.eye += Vec3::new(0.1 * k as f32, 0.0, 0.0);
            let view = CameraMatrices::new(&camera, image.width, image.height);
            let options = RenderOptions::with_aovs(aovs);
            prepared.render_into(&view, &image, &shading, &options, &mut frame).unwrap();
            let fresh = PreparedScene::new(&scene).unwrap().render(&view, &image, &shading, &options).unwrap();
            assert!(fresh.stats.covered_pixels > 500, "view {k} shows too little of the teapot");
            assert!(frame == fresh, "view {k} ({interpolation:?}, two-sided {two_sided}) differs from a fresh render");
        }
    }
}
