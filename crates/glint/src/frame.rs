//! The result of a render: the colour image and the optional AOV buffers.
//!
//! Buffers are row-major, top row first, channels interleaved, `f32`.

/// An arbitrary output variable: a per-pixel quantity besides the colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Aov {
    /// Eye-space distance along the view axis (`-z_eye`); +inf where empty.
    Depth,
    /// World-space unit shading normal; zero where empty.
    Normal,
    /// Coverage times opacity, in [0, 1].
    Alpha,
    /// Index of the visible object in the scene's object list; -1 where empty.
    ObjectId,
    /// The emission term `k_e`.
    Emission,
    /// The ambient terms (global and per light).
    Ambient,
    /// The diffuse terms.
    Diffuse,
    /// The specular terms.
    Specular,
    /// The mean visibility of the lights that cast shadows, in [0, 1]: 1 in
    /// light (and where empty, or where no light casts shadows), 0 in every
    /// one's shadow.
    Shadow,
}

impl Aov {
    /// Every AOV, in a fixed order.
    pub const ALL: [Aov; 9] = [
        Aov::Depth,
        Aov::Normal,
        Aov::Alpha,
        Aov::ObjectId,
        Aov::Emission,
        Aov::Ambient,
        Aov::Diffuse,
        Aov::Specular,
        Aov::Shadow,
    ];

    /// The name used on the command line and in file names
    /// ([`crate::EnumNames`]).
    pub fn name(self) -> &'static str {
        crate::EnumNames::name(self)
    }

    /// Parse a name as given by [`Aov::name`].
    pub fn from_name(name: &str) -> Option<Aov> {
        <Aov as crate::EnumNames>::from_name(name)
    }

    /// Channels per pixel: 1 or 3.
    pub fn channels(self) -> usize {
        match self {
            Aov::Depth | Aov::Alpha | Aov::ObjectId | Aov::Shadow => 1,
            _ => 3,
        }
    }

    /// The value of every channel where nothing is drawn: +inf depth, -1
    /// object, visibility 1, else 0.
    pub fn empty(self) -> f32 {
        match self {
            Aov::Depth => f32::INFINITY,
            Aov::ObjectId => -1.0,
            Aov::Shadow => 1.0,
            _ => 0.0,
        }
    }

    fn bit(self) -> u16 {
        1 << (self as u8)
    }
}

/// A set of AOVs to compute. Buffers not asked for are never allocated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AovSet(u16);

impl AovSet {
    /// No AOVs: colour only.
    pub const NONE: AovSet = AovSet(0);
    /// All AOVs.
    pub const ALL: AovSet = AovSet((1 << Aov::ALL.len()) - 1);

    /// Whether `aov` is in the set.
    pub fn contains(self, aov: Aov) -> bool {
        self.0 & aov.bit() != 0
    }

    /// The set with `aov` added.
    pub fn with(self, aov: Aov) -> AovSet {
        AovSet(self.0 | aov.bit())
    }

    /// Whether any of the four shading terms is asked for.
    pub fn any_term(self) -> bool {
        [Aov::Emission, Aov::Ambient, Aov::Diffuse, Aov::Specular].into_iter().any(|a| self.contains(a))
    }

    /// The AOVs in the set, in [`Aov::ALL`] order.
    pub fn iter(self) -> impl Iterator<Item = Aov> {
        Aov::ALL.into_iter().filter(move |&a| self.contains(a))
    }
}

impl FromIterator<Aov> for AovSet {
    fn from_iter<I: IntoIterator<Item = Aov>>(iter: I) -> Self {
        iter.into_iter().fold(AovSet::NONE, AovSet::with)
    }
}

/// One AOV's pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct AovBuffer {
    /// Which AOV.
    pub aov: Aov,
    /// `width * height * aov.channels()` values.
    pub data: Vec<f32>,
}

/// Counts that explain a picture, notably an empty one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RenderStats {
    /// Triangles submitted.
    pub triangles: usize,
    /// Triangles entirely outside the view volume, or so small that their
    /// bounds hold no sample centre of the image.
    pub outside: usize,
    /// Triangles discarded by face culling.
    pub culled: usize,
    /// Degenerate (zero-area or non-finite) triangles skipped.
    pub degenerate: usize,
    /// Triangles sent to the rasterizer after clipping (a clipped triangle may
    /// become several), counting the small ones that setup finds cover no
    /// sample centre (they would draw nothing).
    pub rasterized: usize,
    /// Pixels with at least one covered sample.
    pub covered_pixels: usize,
}

/// Wall-clock time of each pipeline stage of one render (see
/// [`crate::PreparedScene::render_into`]): where a frame's time goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StageTimes {
    /// Gouraud or flat lighting of the vertices or faces (zero for Phong).
    pub vertex: std::time::Duration,
    /// World to clip space and the sample grid, clipping, culling and
    /// triangle setup.
    pub setup: std::time::Duration,
    /// Binning the set-up triangles into tiles.
    pub binning: std::time::Duration,
    /// Rasterizing, shading and resolving the tiles (and the background).
    pub tiles: std::time::Duration,
}

/// A rendered picture.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGBA, `width * height * 4` values in [0, 1], encoded as the scene's
    /// `output` asks.
    pub color: Vec<f32>,
    /// The AOVs asked for, in [`Aov::ALL`] order.
    pub aovs: Vec<AovBuffer>,
    /// What happened to the triangles.
    pub stats: RenderStats,
}

impl Frame {
    /// A 0 x 0 frame, to be filled by [`crate::PreparedScene::render_into`].
    pub fn empty() -> Frame {
        Frame { width: 0, height: 0, color: Vec::new(), aovs: Vec::new(), stats: RenderStats::default() }
    }

    /// The buffer of `aov`, if it was asked for.
    pub fn aov(&self, aov: Aov) -> Option<&AovBuffer> {
        self.aovs.iter().find(|b| b.aov == aov)
    }

    /// The colour of pixel (`x`, `y`) as RGBA.
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [self.color[i], self.color[i + 1], self.color[i + 2], self.color[i + 3]]
    }

    /// The colour quantized to 8-bit RGBA (round to nearest).
    pub fn rgba8(&self) -> Vec<u8> {
        self.color.iter().map(|&v| quantize8(v)).collect()
    }

    /// [`Frame::rgba8`], with the buffer reserved fallibly: a refused
    /// allocation is an [`crate::Error::resource_limit`].
    pub fn try_rgba8(&self) -> crate::Result<Vec<u8>> {
        let mut bytes = Vec::new();
        crate::budget::try_reserve(&mut bytes, self.color.len(), "8-bit copy of the colour")?;
        bytes.extend(self.color.iter().map(|&v| quantize8(v)));
        Ok(bytes)
    }
}

/// A value in [0, 1] (clamped) to 8 bits, rounded to nearest.
#[inline]
fn quantize8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}
