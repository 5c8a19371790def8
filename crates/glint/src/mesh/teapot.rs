//! The Utah teapot: Martin Newell's 1975 Bezier patch model, tessellated.
//!
//! The data is the classic 32-patch, 306-vertex set (rim, body, handle,
//! spout, lid, and the bottom Frank Crow added later), as distributed in Steve
//! Baker's `teaset` archive (sjbaker.org/teapot/teaset.tgz, from Juhana
//! Kouhia's `teasetorig`, which goes back to Newell's own data) and in Mark
//! Kilgard's OpenGL 4 tessellation examples; the handle, spout, lid and bottom
//! were also checked against the copy in K-3D's Aqsis plugin. It is the
//! version Jim Blinn scaled, about 3.15 units tall. Four vertices (204, 205,
//! 215, 222: points 0.002 off the lid's axis) are part of the data set but
//! unused by its patches.
//!
//! Design rules, and why:
//! - Units and placement are the original's, only turned to glint's y-up
//!   convention: `(x, y, z)_glint = (x, z, -y)_data`, a rotation of -90
//!   degrees about x. The teapot stands on y = 0 with the bottom's centre at
//!   the origin, the lid's knob at y = 3.15 and the spout towards +x
//!   (x in [-3, 3.43], z in [-2, 2]). A scene's `scale` resizes it.
//! - Vertices are welded along patch seams (within [`WELD_TOLERANCE`]) inside
//!   each of the four separate parts, body (rim, body and bottom), handle,
//!   spout and lid, so Phong shading is smooth across seams; the parts are not
//!   welded to each other where they touch (the handle meets the body in a
//!   single point), since their normals differ there.
//! - Normals are analytic: `dP/du x dP/dv` of the patch, averaged over the
//!   patches that share a seam vertex. Where that cross product vanishes (the
//!   collapsed patch edges at the lid's knob and the bottom's centre) the
//!   vertex takes the angle-weighted normal of its triangles instead.
//! - Orientation is derived, not assumed: within each part, patches that
//!   share an edge are made to traverse it in opposite directions, then the
//!   part as a whole is turned so that its signed volume about its centroid is
//!   positive (outward normals, counter-clockwise seen from outside). For this
//!   data set the outcome is uniform: with `u` stepping from row to row of a
//!   patch's 4 x 4 control points (row `i` is `PATCHES[p][4 * i..4 * i + 4]`)
//!   and `v` from column to column, `dP/du x dP/dv` points inward on all 32
//!   patches, bottom included, so every patch is turned (a test pins this).
//!
//! The model is not closed: the lid sits loose in the rim's opening, and the
//! handle and spout are open tubes whose ends meet the body. Render it with
//! back faces culled, as usual, or two-sided to see the inside of the spout.

use std::collections::{HashMap, VecDeque};

use glam::{DVec3, Vec3};

use super::normals::{vertex_normals, NormalWeighting};
use super::Mesh;

/// The largest accepted subdivision count; larger requests are clamped to it
/// (128 gives about a million triangles).
pub const MAX_TEAPOT_SUBDIVISIONS: u32 = 128;

/// Seam vertices closer than this (in the data's units) are welded into one.
pub const WELD_TOLERANCE: f64 = 1e-5;

/// The parts whose patches are welded together, by patch index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Part {
    /// Rim (patches 0..4), body (4..12) and bottom (28..32).
    Body,
    /// Patches 12..16.
    Handle,
    /// Patches 16..20.
    Spout,
    /// Knob and lid, patches 20..28.
    Lid,
}

const PARTS: [Part; 4] = [Part::Body, Part::Handle, Part::Spout, Part::Lid];

fn part_of(patch: usize) -> Part {
    match patch {
        12..=15 => Part::Handle,
        16..=19 => Part::Spout,
        20..=27 => Part::Lid,
        _ => Part::Body,
    }
}

/// The 32 bicubic patches as indices into [`CONTROL_POINTS`]: patch `p`'s
/// control point in row `i`, column `j` is `CONTROL_POINTS[PATCHES[p][4 * i + j]]`.
#[rustfmt::skip]
const PATCHES: [[u16; 16]; 32] = [
    // rim
    [  0,   1,   2,   3,   4,   5,   6,   7,   8,   9,  10,  11,  12,  13,  14,  15],  // 0
    [  3,  16,  17,  18,   7,  19,  20,  21,  11,  22,  23,  24,  15,  25,  26,  27],  // 1
    [ 18,  28,  29,  30,  21,  31,  32,  33,  24,  34,  35,  36,  27,  37,  38,  39],  // 2
    [ 30,  40,  41,   0,  33,  42,  43,   4,  36,  44,  45,   8,  39,  46,  47,  12],  // 3
    // body
    [ 12,  13,  14,  15,  48,  49,  50,  51,  52,  53,  54,  55,  56,  57,  58,  59],  // 4
    [ 15,  25,  26,  27,  51,  60,  61,  62,  55,  63,  64,  65,  59,  66,  67,  68],  // 5
    [ 27,  37,  38,  39,  62,  69,  70,  71,  65,  72,  73,  74,  68,  75,  76,  77],  // 6
    [ 39,  46,  47,  12,  71,  78,  79,  48,  74,  80,  81,  52,  77,  82,  83,  56],  // 7
    [ 56,  57,  58,  59,  84,  85,  86,  87,  88,  89,  90,  91,  92,  93,  94,  95],  // 8
    [ 59,  66,  67,  68,  87,  96,  97,  98,  91,  99, 100, 101,  95, 102, 103, 104],  // 9
    [ 68,  75,  76,  77,  98, 105, 106, 107, 101, 108, 109, 110, 104, 111, 112, 113],  // 10
    [ 77,  82,  83,  56, 107, 114, 115,  84, 110, 116, 117,  88, 113, 118, 119,  92],  // 11
    // handle
    [120, 121, 122, 123, 124, 125, 126, 127, 128, 129, 130, 131, 132, 133, 134, 135],  // 12
    [123, 136, 137, 120, 127, 138, 139, 124, 131, 140, 141, 128, 135, 142, 143, 132],  // 13
    [132, 133, 134, 135, 144, 145, 146, 147, 148, 149, 150, 151,  68, 152, 153, 154],  // 14
    [135, 142, 143, 132, 147, 155, 156, 144, 151, 157, 158, 148, 154, 159, 160,  68],  // 15
    // spout
    [161, 162, 163, 164, 165, 166, 167, 168, 169, 170, 171, 172, 173, 174, 175, 176],  // 16
    [164, 177, 178, 161, 168, 179, 180, 165, 172, 181, 182, 169, 176, 183, 184, 173],  // 17
    [173, 174, 175, 176, 185, 186, 187, 188, 189, 190, 191, 192, 193, 194, 195, 196],  // 18
    [176, 183, 184, 173, 188, 197, 198, 185, 192, 199, 200, 189, 196, 201, 202, 193],  // 19
    // lid
    [203, 203, 203, 203, 206, 207, 208, 209, 210, 210, 210, 210, 211, 212, 213, 214],  // 20
    [203, 203, 203, 203, 209, 216, 217, 218, 210, 210, 210, 210, 214, 219, 220, 221],  // 21
    [203, 203, 203, 203, 218, 223, 224, 225, 210, 210, 210, 210, 221, 226, 227, 228],  // 22
    [203, 203, 203, 203, 225, 229, 230, 206, 210, 210, 210, 210, 228, 231, 232, 211],  // 23
    [211, 212, 213, 214, 233, 234, 235, 236, 237, 238, 239, 240, 241, 242, 243, 244],  // 24
    [214, 219, 220, 221, 236, 245, 246, 247, 240, 248, 249, 250, 244, 251, 252, 253],  // 25
    [221, 226, 227, 228, 247, 254, 255, 256, 250, 257, 258, 259, 253, 260, 261, 262],  // 26
    [228, 231, 232, 211, 256, 263, 264, 233, 259, 265, 266, 237, 262, 267, 268, 241],  // 27
    // bottom
    [269, 269, 269, 269, 278, 279, 280, 281, 274, 275, 276, 277, 270, 271, 272, 273],  // 28
    [269, 269, 269, 269, 281, 288, 289, 290, 277, 285, 286, 287, 273, 282, 283, 284],  // 29
    [269, 269, 269, 269, 290, 297, 298, 299, 287, 294, 295, 296, 284, 291, 292, 293],  // 30
    [269, 269, 269, 269, 299, 304, 305, 278, 296, 302, 303, 274, 293, 300, 301, 270],  // 31
];

/// The 306 control points, in the data's z-up coordinates.
#[rustfmt::skip]
const CONTROL_POINTS: [[f32; 3]; 306] = [
    /*   0 */ [1.4, 0.0, 2.4], [1.4, -0.784, 2.4], [0.784, -1.4, 2.4],
    /*   3 */ [0.0, -1.4, 2.4], [1.3375, 0.0, 2.53125], [1.3375, -0.749, 2.53125],
    /*   6 */ [0.749, -1.3375, 2.53125], [0.0, -1.3375, 2.53125], [1.4375, 0.0, 2.53125],
    /*   9 */ [1.4375, -0.805, 2.53125], [0.805, -1.4375, 2.53125], [0.0, -1.4375, 2.53125],
    /*  12 */ [1.5, 0.0, 2.4], [1.5, -0.84, 2.4], [0.84, -1.5, 2.4],
    /*  15 */ [0.0, -1.5, 2.4], [-0.784, -1.4, 2.4], [-1.4, -0.784, 2.4],
    /*  18 */ [-1.4, 0.0, 2.4], [-0.749, -1.3375, 2.53125], [-1.3375, -0.749, 2.53125],
    /*  21 */ [-1.3375, 0.0, 2.53125], [-0.805, -1.4375, 2.53125], [-1.4375, -0.805, 2.53125],
    /*  24 */ [-1.4375, 0.0, 2.53125], [-0.84, -1.5, 2.4], [-1.5, -0.84, 2.4],
    /*  27 */ [-1.5, 0.0, 2.4], [-1.4, 0.784, 2.4], [-0.784, 1.4, 2.4],
    /*  30 */ [0.0, 1.4, 2.4], [-1.3375, 0.749, 2.53125], [-0.749, 1.3375, 2.53125],
    /*  33 */ [0.0, 1.3375, 2.53125], [-1.4375, 0.805, 2.53125], [-0.805, 1.4375, 2.53125],
    /*  36 */ [0.0, 1.4375, 2.53125], [-1.5, 0.84, 2.4], [-0.84, 1.5, 2.4],
    /*  39 */ [0.0, 1.5, 2.4], [0.784, 1.4, 2.4], [1.4, 0.784, 2.4],
    /*  42 */ [0.749, 1.3375, 2.53125], [1.3375, 0.749, 2.53125], [0.805, 1.4375, 2.53125],
    /*  45 */ [1.4375, 0.805, 2.53125], [0.84, 1.5, 2.4], [1.5, 0.84, 2.4],
    /*  48 */ [1.75, 0.0, 1.875], [1.75, -0.98, 1.875], [0.98, -1.75, 1.875],
    /*  51 */ [0.0, -1.75, 1.875], [2.0, 0.0, 1.35], [2.0, -1.12, 1.35],
    /*  54 */ [1.12, -2.0, 1.35], [0.0, -2.0, 1.35], [2.0, 0.0, 0.9],
    /*  57 */ [2.0, -1.12, 0.9], [1.12, -2.0, 0.9], [0.0, -2.0, 0.9],
    /*  60 */ [-0.98, -1.75, 1.875], [-1.75, -0.98, 1.875], [-1.75, 0.0, 1.875],
    /*  63 */ [-1.12, -2.0, 1.35], [-2.0, -1.12, 1.35], [-2.0, 0.0, 1.35],
    /*  66 */ [-1.12, -2.0, 0.9], [-2.0, -1.12, 0.9], [-2.0, 0.0, 0.9],
    /*  69 */ [-1.75, 0.98, 1.875], [-0.98, 1.75, 1.875], [0.0, 1.75, 1.875],
    /*  72 */ [-2.0, 1.12, 1.35], [-1.12, 2.0, 1.35], [0.0, 2.0, 1.35],
    /*  75 */ [-2.0, 1.12, 0.9], [-1.12, 2.0, 0.9], [0.0, 2.0, 0.9],
    /*  78 */ [0.98, 1.75, 1.875], [1.75, 0.98, 1.875], [1.12, 2.0, 1.35],
    /*  81 */ [2.0, 1.12, 1.35], [1.12, 2.0, 0.9], [2.0, 1.12, 0.9],
    /*  84 */ [2.0, 0.0, 0.45], [2.0, -1.12, 0.45], [1.12, -2.0, 0.45],
    /*  87 */ [0.0, -2.0, 0.45], [1.5, 0.0, 0.225], [1.5, -0.84, 0.225],
    /*  90 */ [0.84, -1.5, 0.225], [0.0, -1.5, 0.225], [1.5, 0.0, 0.15],
    /*  93 */ [1.5, -0.84, 0.15], [0.84, -1.5, 0.15], [0.0, -1.5, 0.15],
    /*  96 */ [-1.12, -2.0, 0.45], [-2.0, -1.12, 0.45], [-2.0, 0.0, 0.45],
    /*  99 */ [-0.84, -1.5, 0.225], [-1.5, -0.84, 0.225], [-1.5, 0.0, 0.225],
    /* 102 */ [-0.84, -1.5, 0.15], [-1.5, -0.84, 0.15], [-1.5, 0.0, 0.15],
    /* 105 */ [-2.0, 1.12, 0.45], [-1.12, 2.0, 0.45], [0.0, 2.0, 0.45],
    /* 108 */ [-1.5, 0.84, 0.225], [-0.84, 1.5, 0.225], [0.0, 1.5, 0.225],
    /* 111 */ [-1.5, 0.84, 0.15], [-0.84, 1.5, 0.15], [0.0, 1.5, 0.15],
    /* 114 */ [1.12, 2.0, 0.45], [2.0, 1.12, 0.45], [0.84, 1.5, 0.225],
    /* 117 */ [1.5, 0.84, 0.225], [0.84, 1.5, 0.15], [1.5, 0.84, 0.15],
    /* 120 */ [-1.6, 0.0, 2.025], [-1.6, -0.3, 2.025], [-1.5, -0.3, 2.25],
    /* 123 */ [-1.5, 0.0, 2.25], [-2.3, 0.0, 2.025], [-2.3, -0.3, 2.025],
    /* 126 */ [-2.5, -0.3, 2.25], [-2.5, 0.0, 2.25], [-2.7, 0.0, 2.025],
    /* 129 */ [-2.7, -0.3, 2.025], [-3.0, -0.3, 2.25], [-3.0, 0.0, 2.25],
    /* 132 */ [-2.7, 0.0, 1.8], [-2.7, -0.3, 1.8], [-3.0, -0.3, 1.8],
    /* 135 */ [-3.0, 0.0, 1.8], [-1.5, 0.3, 2.25], [-1.6, 0.3, 2.025],
    /* 138 */ [-2.5, 0.3, 2.25], [-2.3, 0.3, 2.025], [-3.0, 0.3, 2.25],
    /* 141 */ [-2.7, 0.3, 2.025], [-3.0, 0.3, 1.8], [-2.7, 0.3, 1.8],
    /* 144 */ [-2.7, 0.0, 1.575], [-2.7, -0.3, 1.575], [-3.0, -0.3, 1.35],
    /* 147 */ [-3.0, 0.0, 1.35], [-2.5, 0.0, 1.125], [-2.5, -0.3, 1.125],
    /* 150 */ [-2.65, -0.3, 0.9375], [-2.65, 0.0, 0.9375], [-2.0, -0.3, 0.9],
    /* 153 */ [-1.9, -0.3, 0.6], [-1.9, 0.0, 0.6], [-3.0, 0.3, 1.35],
    /* 156 */ [-2.7, 0.3, 1.575], [-2.65, 0.3, 0.9375], [-2.5, 0.3, 1.125],
    /* 159 */ [-1.9, 0.3, 0.6], [-2.0, 0.3, 0.9], [1.7, 0.0, 1.425],
    /* 162 */ [1.7, -0.66, 1.425], [1.7, -0.66, 0.6], [1.7, 0.0, 0.6],
    /* 165 */ [2.6, 0.0, 1.425], [2.6, -0.66, 1.425], [3.1, -0.66, 0.825],
    /* 168 */ [3.1, 0.0, 0.825], [2.3, 0.0, 2.1], [2.3, -0.25, 2.1],
    /* 171 */ [2.4, -0.25, 2.025], [2.4, 0.0, 2.025], [2.7, 0.0, 2.4],
    /* 174 */ [2.7, -0.25, 2.4], [3.3, -0.25, 2.4], [3.3, 0.0, 2.4],
    /* 177 */ [1.7, 0.66, 0.6], [1.7, 0.66, 1.425], [3.1, 0.66, 0.825],
    /* 180 */ [2.6, 0.66, 1.425], [2.4, 0.25, 2.025], [2.3, 0.25, 2.1],
    /* 183 */ [3.3, 0.25, 2.4], [2.7, 0.25, 2.4], [2.8, 0.0, 2.475],
    /* 186 */ [2.8, -0.25, 2.475], [3.525, -0.25, 2.49375], [3.525, 0.0, 2.49375],
    /* 189 */ [2.9, 0.0, 2.475], [2.9, -0.15, 2.475], [3.45, -0.15, 2.5125],
    /* 192 */ [3.45, 0.0, 2.5125], [2.8, 0.0, 2.4], [2.8, -0.15, 2.4],
    /* 195 */ [3.2, -0.15, 2.4], [3.2, 0.0, 2.4], [3.525, 0.25, 2.49375],
    /* 198 */ [2.8, 0.25, 2.475], [3.45, 0.15, 2.5125], [2.9, 0.15, 2.475],
    /* 201 */ [3.2, 0.15, 2.4], [2.8, 0.15, 2.4], [0.0, 0.0, 3.15],
    /* 204 */ [0.0, -0.002, 3.15], [0.002, 0.0, 3.15], [0.8, 0.0, 3.15],
    /* 207 */ [0.8, -0.45, 3.15], [0.45, -0.8, 3.15], [0.0, -0.8, 3.15],
    /* 210 */ [0.0, 0.0, 2.85], [0.2, 0.0, 2.7], [0.2, -0.112, 2.7],
    /* 213 */ [0.112, -0.2, 2.7], [0.0, -0.2, 2.7], [-0.002, 0.0, 3.15],
    /* 216 */ [-0.45, -0.8, 3.15], [-0.8, -0.45, 3.15], [-0.8, 0.0, 3.15],
    /* 219 */ [-0.112, -0.2, 2.7], [-0.2, -0.112, 2.7], [-0.2, 0.0, 2.7],
    /* 222 */ [0.0, 0.002, 3.15], [-0.8, 0.45, 3.15], [-0.45, 0.8, 3.15],
    /* 225 */ [0.0, 0.8, 3.15], [-0.2, 0.112, 2.7], [-0.112, 0.2, 2.7],
    /* 228 */ [0.0, 0.2, 2.7], [0.45, 0.8, 3.15], [0.8, 0.45, 3.15],
    /* 231 */ [0.112, 0.2, 2.7], [0.2, 0.112, 2.7], [0.4, 0.0, 2.55],
    /* 234 */ [0.4, -0.224, 2.55], [0.224, -0.4, 2.55], [0.0, -0.4, 2.55],
    /* 237 */ [1.3, 0.0, 2.55], [1.3, -0.728, 2.55], [0.728, -1.3, 2.55],
    /* 240 */ [0.0, -1.3, 2.55], [1.3, 0.0, 2.4], [1.3, -0.728, 2.4],
    /* 243 */ [0.728, -1.3, 2.4], [0.0, -1.3, 2.4], [-0.224, -0.4, 2.55],
    /* 246 */ [-0.4, -0.224, 2.55], [-0.4, 0.0, 2.55], [-0.728, -1.3, 2.55],
    /* 249 */ [-1.3, -0.728, 2.55], [-1.3, 0.0, 2.55], [-0.728, -1.3, 2.4],
    /* 252 */ [-1.3, -0.728, 2.4], [-1.3, 0.0, 2.4], [-0.4, 0.224, 2.55],
    /* 255 */ [-0.224, 0.4, 2.55], [0.0, 0.4, 2.55], [-1.3, 0.728, 2.55],
    /* 258 */ [-0.728, 1.3, 2.55], [0.0, 1.3, 2.55], [-1.3, 0.728, 2.4],
    /* 261 */ [-0.728, 1.3, 2.4], [0.0, 1.3, 2.4], [0.224, 0.4, 2.55],
    /* 264 */ [0.4, 0.224, 2.55], [0.728, 1.3, 2.55], [1.3, 0.728, 2.55],
    /* 267 */ [0.728, 1.3, 2.4], [1.3, 0.728, 2.4], [0.0, 0.0, 0.0],
    /* 270 */ [1.5, 0.0, 0.15], [1.5, 0.84, 0.15], [0.84, 1.5, 0.15],
    /* 273 */ [0.0, 1.5, 0.15], [1.5, 0.0, 0.075], [1.5, 0.84, 0.075],
    /* 276 */ [0.84, 1.5, 0.075], [0.0, 1.5, 0.075], [1.425, 0.0, 0.0],
    /* 279 */ [1.425, 0.798, 0.0], [0.798, 1.425, 0.0], [0.0, 1.425, 0.0],
    /* 282 */ [-0.84, 1.5, 0.15], [-1.5, 0.84, 0.15], [-1.5, 0.0, 0.15],
    /* 285 */ [-0.84, 1.5, 0.075], [-1.5, 0.84, 0.075], [-1.5, 0.0, 0.075],
    /* 288 */ [-0.798, 1.425, 0.0], [-1.425, 0.798, 0.0], [-1.425, 0.0, 0.0],
    /* 291 */ [-1.5, -0.84, 0.15], [-0.84, -1.5, 0.15], [0.0, -1.5, 0.15],
    /* 294 */ [-1.5, -0.84, 0.075], [-0.84, -1.5, 0.075], [0.0, -1.5, 0.075],
    /* 297 */ [-1.425, -0.798, 0.0], [-0.798, -1.425, 0.0], [0.0, -1.425, 0.0],
    /* 300 */ [0.84, -1.5, 0.15], [1.5, -0.84, 0.15], [0.84, -1.5, 0.075],
    /* 303 */ [1.5, -0.84, 0.075], [0.798, -1.425, 0.0], [1.425, -0.798, 0.0],
];

/// Cubic Bernstein basis at `t` and its derivative.
fn bernstein(t: f64) -> ([f64; 4], [f64; 4]) {
    let s = 1.0 - t;
    let value = [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t];
    let derivative = [-3.0 * s * s, 3.0 * s * s - 6.0 * t * s, 6.0 * t * s - 3.0 * t * t, 3.0 * t * t];
    (value, derivative)
}

/// A control point in glint's y-up frame: `(x, y, z) -> (x, z, -y)`.
fn control_point(index: u16) -> DVec3 {
    let [x, y, z] = CONTROL_POINTS[index as usize];
    DVec3::new(x as f64, z as f64, -(y as f64))
}

/// A point of a patch and its derivative normal `dP/du x dP/dv` (not normalized).
fn evaluate(controls: &[DVec3; 16], u: f64, v: f64) -> (DVec3, DVec3) {
    let (bu, dbu) = bernstein(u);
    let (bv, dbv) = bernstein(v);
    let (mut p, mut du, mut dv) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    for i in 0..4 {
        for j in 0..4 {
            let c = controls[4 * i + j];
            p += c * (bu[i] * bv[j]);
            du += c * (dbu[i] * bv[j]);
            dv += c * (bu[i] * dbv[j]);
        }
    }
    (p, du.cross(dv))
}

/// Merges points closer than [`WELD_TOLERANCE`], by a hash grid whose cells
/// are at least that wide (so a match is in the same or a neighbouring cell).
#[derive(Default)]
struct Welder {
    cells: HashMap<[i64; 3], Vec<u32>>,
}

impl Welder {
    const CELL: f64 = 4.0 * WELD_TOLERANCE;

    fn insert(&mut self, p: DVec3, positions: &mut Vec<DVec3>) -> u32 {
        let cell = (p / Self::CELL).floor();
        let key = [cell.x as i64, cell.y as i64, cell.z as i64];
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let near = [key[0] + dx, key[1] + dy, key[2] + dz];
                    if let Some(found) = self.cells.get(&near).and_then(|list| {
                        list.iter().copied().find(|&i| positions[i as usize].distance(p) <= WELD_TOLERANCE)
                    }) {
                        return found;
                    }
                }
            }
        }
        positions.push(p);
        let index = positions.len() as u32 - 1;
        self.cells.entry(key).or_default().push(index);
        index
    }
}

/// One patch after sampling: the welded vertex of each grid sample, the
/// derivative normal there (zero where it vanishes) and the grid's triangles
/// in the patch's own winding, degenerate ones dropped.
struct SampledPatch {
    vertices: Vec<u32>,
    normals: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
}

/// Evaluate every patch on an `(n + 1)^2` grid, welding the samples within
/// each part; returns the patches and the welded positions (y up).
fn sample(n: u32) -> (Vec<SampledPatch>, Vec<DVec3>) {
    let side = n as usize + 1;
    let mut positions: Vec<DVec3> = Vec::new();
    let mut welders: HashMap<Part, Welder> = HashMap::new();

    let patches: Vec<SampledPatch> = PATCHES
        .iter()
        .enumerate()
        .map(|(index, patch)| {
            let controls = patch.map(control_point);
            let welder = welders.entry(part_of(index)).or_default();
            let mut vertices = Vec::with_capacity(side * side);
            let mut normals = Vec::with_capacity(side * side);
            for k in 0..side {
                for l in 0..side {
                    let (p, normal) = evaluate(&controls, k as f64 / n as f64, l as f64 / n as f64);
                    vertices.push(welder.insert(p, &mut positions));
                    // Derivatives are of the order of the model's size (1 to 10)
                    // except on a collapsed edge, where one is rounding noise.
                    normals.push(if normal.length() > 1e-9 { normal.normalize() } else { DVec3::ZERO });
                }
            }
            // Cell (k, l) has corners a = (k, l), b = (k + 1, l), c = (k + 1, l + 1),
            // d = (k, l + 1); (a, b, c) and (a, c, d) wind like dP/du x dP/dv.
            let mut triangles = Vec::with_capacity(2 * side * side);
            for k in 0..side - 1 {
                for l in 0..side - 1 {
                    let at = |k: usize, l: usize| vertices[k * side + l];
                    let (a, b, c, d) = (at(k, l), at(k + 1, l), at(k + 1, l + 1), at(k, l + 1));
                    for tri in [[a, b, c], [a, c, d]] {
                        if tri[0] != tri[1] && tri[1] != tri[2] && tri[2] != tri[0] {
                            triangles.push(tri);
                        }
                    }
                }
            }
            SampledPatch { vertices, normals, triangles }
        })
        .collect();
    (patches, positions)
}

/// The Utah teapot, each of its 32 patches evaluated on a
/// `(subdivisions + 1)^2` grid of parameter values (`subdivisions` clamped to
/// 1..=[`MAX_TEAPOT_SUBDIVISIONS`]) and split into two triangles per grid
/// cell.
///
/// `64 n^2 - 8 n` triangles for `n` subdivisions (4032 for 8): the triangles
/// that collapse to a line at the lid's knob and the bottom's centre are
/// dropped. Positions in the original units (3.15 tall), y up, spout towards
/// +x; see the module documentation for the welding, normals and orientation.
///
/// Use at least 6 (8 is a good default): coarser grids under-sample the
/// spout's rolled lip and the knob, and a few triangles there face away from
/// their vertex normals; at 1 the handle and spout flatten into two-sided
/// sheets.
pub fn teapot(subdivisions: u32) -> Mesh {
    let (patches, positions) = sample(subdivisions.clamp(1, MAX_TEAPOT_SUBDIVISIONS));

    let flipped = orientations(&patches, &positions);

    let mut triangles = Vec::with_capacity(patches.iter().map(|p| p.triangles.len()).sum());
    let mut normal_sums = vec![DVec3::ZERO; positions.len()];
    for (patch, &flip) in patches.iter().zip(&flipped) {
        let sign = if flip { -1.0 } else { 1.0 };
        triangles.extend(patch.triangles.iter().map(|&[a, b, c]| if flip { [a, c, b] } else { [a, b, c] }));
        for (&vertex, &normal) in patch.vertices.iter().zip(&patch.normals) {
            normal_sums[vertex as usize] += normal * sign;
        }
    }

    let positions: Vec<Vec3> = positions.iter().map(|p| p.as_vec3()).collect();
    let fallback = vertex_normals(&positions, &triangles, NormalWeighting::Angle);
    let normals = normal_sums
        .iter()
        .zip(&fallback)
        .map(|(sum, &generated)| {
            let length = sum.length();
            if length > 1e-6 {
                (*sum / length).as_vec3().normalize()
            } else {
                generated
            }
        })
        .collect();

    Mesh {
        positions,
        normals,
        colors: Vec::new(),
        texcoords: Vec::new(),
        triangles,
        triangle_materials: Vec::new(),
        materials: Vec::new(),
    }
}

/// Which patches to turn over (reverse the winding of) so that every part is
/// consistently oriented with outward normals.
fn orientations(patches: &[SampledPatch], positions: &[DVec3]) -> Vec<bool> {
    // Who uses each undirected edge, and in which direction.
    let mut edges: HashMap<(u32, u32), Vec<(usize, bool)>> = HashMap::new();
    for (index, patch) in patches.iter().enumerate() {
        for tri in &patch.triangles {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                edges.entry((a.min(b), a.max(b))).or_default().push((index, a < b));
            }
        }
    }
    // neighbours[p] = (q, same): p and q share an edge; `same` when they
    // traverse it the same way, so that exactly one of them must be turned.
    let mut neighbours: Vec<Vec<(usize, bool)>> = vec![Vec::new(); patches.len()];
    for uses in edges.values() {
        if let [(p, p_forward), (q, q_forward)] = uses[..] {
            if p != q {
                neighbours[p].push((q, p_forward == q_forward));
                neighbours[q].push((p, p_forward == q_forward));
            }
        }
    }

    let mut flipped: Vec<Option<bool>> = vec![None; patches.len()];
    for part in PARTS {
        let members: Vec<usize> = (0..patches.len()).filter(|&p| part_of(p) == part).collect();
        // Breadth-first from each not yet reached patch of the part.
        for &start in &members {
            if flipped[start].is_some() {
                continue;
            }
            flipped[start] = Some(false);
            let mut queue = VecDeque::from([start]);
            while let Some(p) = queue.pop_front() {
                let turn = flipped[p].unwrap_or(false);
                for &(q, same) in &neighbours[p] {
                    if flipped[q].is_none() {
                        flipped[q] = Some(turn ^ same);
                        queue.push_back(q);
                    }
                }
            }
        }
        // Turn the whole part outward: positive signed volume about its centroid.
        let used: Vec<u32> = members.iter().flat_map(|&p| patches[p].vertices.iter().copied()).collect();
        let centroid = used.iter().map(|&v| positions[v as usize]).sum::<DVec3>() / used.len() as f64;
        let volume: f64 = members
            .iter()
            .flat_map(|&p| {
                let turn = flipped[p].unwrap_or(false);
                patches[p].triangles.iter().map(move |&tri| (turn, tri))
            })
            .map(|(turn, tri)| {
                let [a, b, c] = tri.map(|v| positions[v as usize] - centroid);
                let volume = a.dot(b.cross(c));
                if turn {
                    -volume
                } else {
                    volume
                }
            })
            .sum();
        if volume < 0.0 {
            for &p in &members {
                flipped[p] = Some(!flipped[p].unwrap_or(false));
            }
        }
    }
    flipped.into_iter().map(|f| f.unwrap_or(false)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes::tests::{assert_normals_consistent, edge_report};

    /// Patch `p`'s 16 control points in the data's frame.
    fn data_points(p: usize) -> Vec<[f32; 3]> {
        PATCHES[p].iter().map(|&i| CONTROL_POINTS[i as usize]).collect()
    }

    /// The normals of the vertices within 1e-4 of `p`.
    fn normals_at(mesh: &Mesh, p: Vec3) -> Vec<Vec3> {
        mesh.positions.iter().zip(&mesh.normals).filter(|(q, _)| q.distance(p) < 1e-4).map(|(_, &n)| n).collect()
    }

    #[test]
    fn data_indices_are_in_range_and_all_but_four_points_are_used() {
        let mut used = [false; 306];
        for patch in &PATCHES {
            for &i in patch {
                assert!((i as usize) < CONTROL_POINTS.len());
                used[i as usize] = true;
            }
        }
        let unused: Vec<usize> = (0..306).filter(|&i| !used[i]).collect();
        assert_eq!(unused, [204, 205, 215, 222]);
    }

    #[test]
    fn data_quadrants_are_quarter_turns_of_each_other() {
        // Rim, upper body, lower body, knob, lid and bottom are each four
        // patches, one per quadrant: patch k + 1 is patch k turned by 90 degrees
        // about the z axis, point for point, in one sense for the whole group.
        // A typo in any control point breaks this.
        let turn = |[x, y, z]: [f32; 3], sense: f32| [-y * sense, x * sense, z];
        for first in [0, 4, 8, 20, 24, 28] {
            let sense_fits = |sense: f32| {
                (0..4).all(|k| {
                    let (this, next) = (data_points(first + k), data_points(first + (k + 1) % 4));
                    this.iter().zip(&next).all(|(&a, &b)| turn(a, sense) == b)
                })
            };
            assert!(sense_fits(1.0) || sense_fits(-1.0), "patches {first}..{}", first + 4);
        }
    }

    #[test]
    fn data_handle_and_spout_halves_mirror_each_other() {
        // Each half-tube's partner is its mirror image in the y = 0 plane with
        // the columns reversed.
        for (p, q) in [(12, 13), (14, 15), (16, 17), (18, 19)] {
            let (a, b) = (data_points(p), data_points(q));
            for i in 0..4 {
                for j in 0..4 {
                    let [x, y, z] = a[4 * i + 3 - j];
                    assert_eq!(b[4 * i + j], [x, -y, z], "patches {p} and {q}, row {i}, column {j}");
                }
            }
        }
    }

    #[test]
    fn every_patch_of_the_data_winds_inward_and_is_turned() {
        for n in [2, 8] {
            let (patches, positions) = sample(n);
            assert_eq!(orientations(&patches, &positions), vec![true; 32]);
        }
    }

    #[test]
    fn triangle_count() {
        for n in [1u32, 2, 3, 8] {
            assert_eq!(teapot(n).triangle_count() as u32, 64 * n * n - 8 * n, "n = {n}");
        }
        assert_eq!(teapot(0).triangle_count(), teapot(1).triangle_count());
    }

    #[test]
    fn stands_on_y_zero_with_the_spout_towards_plus_x() {
        let (lo, hi) = teapot(8).bounds().unwrap();
        // Handle's outermost control points at x = -3 are on the surface; the
        // spout's tip bulges to about 3.43 (its control polygon 3.3, 3.525,
        // 3.45, 3.2 peaks near t = 0.4 at 3.434); the bottom's centre is the
        // origin, the knob's top y = 3.15; the body's radius is 2.
        assert!((lo.x + 3.0).abs() < 1e-5, "{lo}");
        assert!(hi.x > 3.42 && hi.x < 3.44, "{hi}");
        assert!(lo.y.abs() < 1e-6 && (hi.y - 3.15).abs() < 1e-5, "{lo} {hi}");
        assert!((lo.z + 2.0).abs() < 1e-5 && (hi.z - 2.0).abs() < 1e-5, "{lo} {hi}");
    }

    #[test]
    fn seams_are_welded_and_windings_agree() {
        for n in [2, 4, 8] {
            let report = edge_report(&teapot(n), false);
            // No edge is used twice in one direction or by three triangles, and
            // the only holes are the six open rims of the model: the body's
            // opening, the lid's edge, and both ends of handle and spout.
            assert_eq!(report.bad, 0, "n = {n}: {report:?}");
            assert_eq!(report.boundary_loops, 6, "n = {n}: {report:?}");
        }
    }

    #[test]
    fn only_the_handles_foot_touches_another_part() {
        // Within a part every seam is welded, so the only distinct vertices at
        // the same place are where the handle's lower end meets the body, at
        // the data's control point (-2, 0, 0.9).
        let mesh = teapot(8);
        let mut close = Vec::new();
        for (i, p) in mesh.positions.iter().enumerate() {
            for q in &mesh.positions[i + 1..] {
                if p.distance(*q) < 1e-4 {
                    close.push(*p);
                }
            }
        }
        assert_eq!(close.len(), 1, "{close:?}");
        assert!(close[0].distance(Vec3::new(-2.0, 0.9, 0.0)) < 1e-5);
    }

    #[test]
    fn normals_are_unit_and_agree_with_the_windings() {
        for n in [6, 8, 16] {
            assert_normals_consistent(&teapot(n));
        }
    }

    #[test]
    fn normals_point_outward() {
        let mesh = teapot(8);
        let single = |p: Vec3| {
            let found = normals_at(&mesh, p);
            assert_eq!(found.len(), 1, "vertices at {p}");
            found[0]
        };
        // Points where the exact normal is known from the control net.
        assert!(single(Vec3::new(0.0, 3.15, 0.0)).dot(Vec3::Y) > 0.9999, "knob top");
        assert!(single(Vec3::ZERO).dot(-Vec3::Y) > 0.9999, "bottom centre");
        assert!(single(Vec3::new(2.0, 0.9, 0.0)).dot(Vec3::X) > 0.9999, "body, front");
        assert!(single(Vec3::new(0.0, 0.9, 2.0)).dot(Vec3::Z) > 0.9999, "body, side");
        assert!(single(Vec3::new(0.0, 0.9, -2.0)).dot(-Vec3::Z) > 0.9999, "body, other side");
        assert!(single(Vec3::new(-3.0, 1.8, 0.0)).dot(-Vec3::X) > 0.9999, "handle, outer");
        assert!(single(Vec3::new(1.7, 1.425, 0.0)).dot(Vec3::Y) > 0.9999, "spout, top of its base");
        assert!(single(Vec3::new(1.7, 0.6, 0.0)).y < -0.9, "spout, underside of its base");

        // The body's side, away from handle and spout, faces away from the axis;
        // the lid's flat ring faces up.
        let mut body = 0;
        let mut lid = 0;
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            let r = (p.x * p.x + p.z * p.z).sqrt();
            if p.y > 0.2 && p.y < 2.3 && p.z.abs() > 0.7 && r > 1.0 {
                assert!(Vec3::new(p.x, 0.0, p.z).dot(*n) / r > 0.5, "body vertex {p}, normal {n}");
                body += 1;
            }
            if p.y > 2.45 && r > 0.5 && r < 1.25 {
                assert!(n.y > 0.5, "lid vertex {p}, normal {n}");
                lid += 1;
            }
        }
        assert!(body > 100 && lid > 30, "{body} body and {lid} lid vertices checked");
    }
}
