//! The mip chain: each level a box filter of the one above, in linear light.
//!
//! Level sizes are OpenGL's: level `l + 1` is `max(1, floor(w / 2))` by
//! `max(1, floor(h / 2))`, down to 1x1. OpenGL leaves the filter to the
//! implementation; glint's is the exact box: each texel of the smaller level
//! is the mean of the area of the larger level it covers (texel `i` of `m`
//! covers `[i n / m, (i + 1) n / m)` of the `n` texels above), weighted by
//! overlap. For even sizes that is the 2x2 box (weights 1/4); for an odd
//! size the middle texel of each three is shared by two texels below with
//! half weight each (`5 -> 2`: weights 2/5, 2/5, 1/5), so no texel is
//! dropped and the mean of a level is the mean of level 0. Sums are taken in
//! f64 and rounded once. Alpha is filtered like the colour channels (not
//! premultiplied), as `glGenerateMipmap` does.

use super::Level;

/// The weights of the `n` texels of one axis in each of the `m` texels of the
/// next level: `(first texel, weights)` per texel below.
fn axis_weights(n: u32, m: u32) -> Vec<(usize, Vec<f64>)> {
    let (n64, m64) = (n as u64, m as u64);
    (0..m64)
        .map(|i| {
            let (lo, hi) = (i * n64, (i + 1) * n64);
            let first = lo / m64;
            let last = (hi - 1) / m64;
            let weights = (first..=last)
                .map(|k| {
                    let overlap = hi.min((k + 1) * m64) - lo.max(k * m64);
                    overlap as f64 / n64 as f64
                })
                .collect();
            (first as usize, weights)
        })
        .collect()
}

/// The next level below `level`.
pub fn next(level: &Level) -> Level {
    let (w, h) = (level.width, level.height);
    let (mw, mh) = ((w / 2).max(1), (h / 2).max(1));
    let (wx, wy) = (axis_weights(w, mw), axis_weights(h, mh));
    // Horizontal pass into f64, then vertical, rounding once.
    let mut rows = vec![[0f64; 4]; (mw as usize) * (h as usize)];
    for j in 0..h as usize {
        for (i, (first, weights)) in wx.iter().enumerate() {
            let mut sum = [0f64; 4];
            for (k, weight) in weights.iter().enumerate() {
                let texel = level.texels[j * w as usize + first + k];
                for c in 0..4 {
                    sum[c] += weight * texel[c] as f64;
                }
            }
            rows[j * mw as usize + i] = sum;
        }
    }
    let mut texels = Vec::with_capacity((mw as usize) * (mh as usize));
    for (first, weights) in &wy {
        for i in 0..mw as usize {
            let mut sum = [0f64; 4];
            for (k, weight) in weights.iter().enumerate() {
                let row = rows[(first + k) * mw as usize + i];
                for c in 0..4 {
                    sum[c] += weight * row[c];
                }
            }
            texels.push(sum.map(|v| v as f32));
        }
    }
    Level { width: mw, height: mh, texels }
}

/// The whole chain from `level0` down to 1x1.
pub fn chain(level0: Level) -> Vec<Level> {
    let mut levels = vec![level0];
    loop {
        let last = levels.last().expect("the chain starts with level 0");
        if last.width == 1 && last.height == 1 {
            return levels;
        }
        let below = next(last);
        levels.push(below);
    }
}
