//! Shadows: whether anything lies between a surface point and a light.
//!
//! Design rule: a shadow is exact. Visibility is a ray cast from the shaded
//! point to the light through a bounding volume hierarchy over every
//! triangle of the world ([`Occluders`]), built once per scene in
//! `PreparedScene::new` when some light casts shadows, and shared by every
//! view of that scene (the world is in world space, so nothing depends on
//! the camera). A shadow map would be faster per sample but is an
//! approximation with its own artefacts (acne, peter-panning, aliased
//! edges, a resolution to choose); a ray is what Mitsuba 3, the reference,
//! computes, so the shadowed region is the same set of samples.
//!
//! The ray leaves the point at a distance [`ray_offset`] along its
//! direction, so the point's own triangle (on which it lies, up to
//! rounding) does not shadow it; that offset scales with the coordinates'
//! magnitude, as rounding does. A ray is traced only where the light
//! reaches the surface at all (`N.L > 0`), and stops at its first hit.
//!
//! The traversal is scalar code, out of line: its branches depend on the
//! data, and its result is a boolean, so every ISA and the scalar path get
//! the same visibility by construction. The lanes of a block (neighbouring
//! points, one light: coherent rays) walk the hierarchy together, each
//! node's box tested for every lane at once, each lane keeping to the nodes
//! its own ray meets ([`Occluders::blocked_lanes`]).

use glam::Vec3;

use crate::wide::{Lanes, V3};

/// Triangles per leaf at most (fewer where the surface area heuristic says
/// a split pays).
const LEAF_TRIANGLES: usize = 4;
/// Bins of the surface area heuristic along the split axis.
const BINS: usize = 16;
/// The deepest a node may be: the traversal's stack has room for a path
/// this long (a deeper subtree becomes one larger leaf).
const MAX_DEPTH: usize = 60;

/// One node of the hierarchy: a box and either two children (`count == 0`,
/// at `first` and `first + 1`) or `count` triangles from `first`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    min: Vec3,
    max: Vec3,
    first: u32,
    count: u32,
}

/// A triangle as the intersection test reads it: a corner and two edges.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Triangle {
    v0: Vec3,
    e1: Vec3,
    e2: Vec3,
}

/// Every triangle of a world, in a bounding volume hierarchy, for shadow
/// rays.
#[derive(Clone, PartialEq)]
pub struct Occluders {
    nodes: Vec<Node>,
    triangles: Vec<Triangle>,
}

impl std::fmt::Debug for Occluders {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Occluders").field("nodes", &self.nodes.len()).field("triangles", &self.triangles.len()).finish()
    }
}

/// The bounds of a set of boxes or points.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    min: Vec3,
    max: Vec3,
}

impl Bounds {
    const EMPTY: Bounds = Bounds { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    fn grow(&mut self, min: Vec3, max: Vec3) {
        self.min = self.min.min(min);
        self.max = self.max.max(max);
    }

    fn half_area(&self) -> f32 {
        let d = (self.max - self.min).max(Vec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

impl Occluders {
    /// Bytes the hierarchy of `triangles` triangles takes at most (for the
    /// memory budget): a triangle record and a triangle index each, and at
    /// most `2 n - 1` nodes.
    pub fn bytes_for(triangles: usize) -> u64 {
        let n = triangles as u64;
        n * (std::mem::size_of::<Triangle>() as u64 + 4 + 2 * 12) + (2 * n).max(1) * std::mem::size_of::<Node>() as u64
    }

    /// The hierarchy over `triangles` (indices into `positions`). Triangles
    /// of no area cannot occlude and are left out.
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]]) -> Occluders {
        let corners = |t: &[u32; 3]| t.map(|i| positions[i as usize]);
        let mut order: Vec<u32> = Vec::with_capacity(triangles.len());
        let mut boxes: Vec<(Vec3, Vec3)> = Vec::with_capacity(triangles.len());
        for (i, t) in triangles.iter().enumerate() {
            let [a, b, c] = corners(t);
            let area = (b - a).cross(c - a).length_squared();
            if area > 0.0 && area.is_finite() {
                order.push(i as u32);
            }
            boxes.push((a.min(b).min(c), a.max(b).max(c)));
        }
        let centroid = |i: u32| {
            let (lo, hi) = boxes[i as usize];
            (lo + hi) * 0.5
        };
        let mut nodes = vec![Node { min: Vec3::ZERO, max: Vec3::ZERO, first: 0, count: 0 }];
        // (node, start, end, depth) still to build.
        let mut work = vec![(0usize, 0usize, order.len(), 0usize)];
        while let Some((node, start, end, depth)) = work.pop() {
            let items = &mut order[start..end];
            let mut bounds = Bounds::EMPTY;
            let mut centres = Bounds::EMPTY;
            for &i in items.iter() {
                let (lo, hi) = boxes[i as usize];
                bounds.grow(lo, hi);
                let c = centroid(i);
                centres.grow(c, c);
            }
            let count = items.len();
            let leaf = |nodes: &mut Vec<Node>| {
                nodes[node] = Node { min: bounds.min, max: bounds.max, first: start as u32, count: count as u32 }
            };
            if count <= LEAF_TRIANGLES || depth >= MAX_DEPTH {
                leaf(&mut nodes);
                continue;
            }
            let extent = centres.max - centres.min;
            let axis = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let (lo, span) = (centres.min[axis], extent[axis]);
            let split = if span > 0.0 {
                let bin_of = |i: u32| (((centroid(i)[axis] - lo) / span * BINS as f32) as usize).min(BINS - 1);
                let mut bins = [(Bounds::EMPTY, 0usize); BINS];
                for &i in items.iter() {
                    let (blo, bhi) = boxes[i as usize];
                    let b = &mut bins[bin_of(i)];
                    b.0.grow(blo, bhi);
                    b.1 += 1;
                }
                // Cost of splitting after bin k: areas times counts on each side.
                let mut right = [0.0f32; BINS];
                let mut acc = (Bounds::EMPTY, 0usize);
                for k in (1..BINS).rev() {
                    acc.0.grow(bins[k].0.min, bins[k].0.max);
                    acc.1 += bins[k].1;
                    right[k - 1] = acc.0.half_area() * acc.1 as f32;
                }
                let mut acc = (Bounds::EMPTY, 0usize);
                let mut best = (f32::INFINITY, 0usize);
                for k in 0..BINS - 1 {
                    acc.0.grow(bins[k].0.min, bins[k].0.max);
                    acc.1 += bins[k].1;
                    let cost = acc.0.half_area() * acc.1 as f32 + right[k];
                    if acc.1 > 0 && acc.1 < count && cost < best.0 {
                        best = (cost, k);
                    }
                }
                if best.0.is_finite() {
                    let k = best.1;
                    let mut mid = 0;
                    for j in 0..count {
                        if bin_of(items[j]) <= k {
                            items.swap(j, mid);
                            mid += 1;
                        }
                    }
                    mid
                } else {
                    count / 2
                }
            } else {
                // Every centroid at one point: halve the list.
                count / 2
            };
            let left = nodes.len();
            nodes.push(Node { min: Vec3::ZERO, max: Vec3::ZERO, first: 0, count: 0 });
            nodes.push(Node { min: Vec3::ZERO, max: Vec3::ZERO, first: 0, count: 0 });
            nodes[node] = Node { min: bounds.min, max: bounds.max, first: left as u32, count: 0 };
            work.push((left + 1, start + split, end, depth + 1));
            work.push((left, start, start + split, depth + 1));
        }
        let triangles = order
            .iter()
            .map(|&i| {
                let [a, b, c] = corners(&triangles[i as usize]);
                Triangle { v0: a, e1: b - a, e2: c - a }
            })
            .collect();
        Occluders { nodes, triangles }
    }

    /// Number of triangles that can occlude.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether no triangle can occlude.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Whether a triangle meets the ray `origin + t dir` for `t` in
    /// `(t_min, t_max)`: the first hit found ends the search.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> bool {
        self.any_hit(origin, dir, t_min, t_max)
    }

    /// Whether a triangle meets the ray `origin + t dir` for `t` in
    /// `(t_min, t_max)`: the walk of the hierarchy, stopped at the first
    /// hit.
    #[inline(never)]
    fn any_hit(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> bool {
        if self.triangles.is_empty() {
            return false;
        }
        let inv = dir.recip();
        let mut stack = [0u32; MAX_DEPTH + 2];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            // The slab test; a NaN (a zero direction component on a slab's
            // plane) is dropped by min and max.
            let t0 = (node.min - origin) * inv;
            let t1 = (node.max - origin) * inv;
            let near = t0.min(t1).max_element().max(t_min);
            let far = t0.max(t1).min_element().min(t_max);
            if near > far {
                continue;
            }
            if node.count == 0 {
                stack[top] = node.first;
                stack[top + 1] = node.first + 1;
                top += 2;
                continue;
            }
            let first = node.first as usize;
            if self.triangles[first..first + node.count as usize].iter().any(|tri| hits(tri, origin, dir, t_min, t_max))
            {
                return true;
            }
        }
        false
    }

    /// Per lane, 1 where the segment from `p` towards unit `l` (up to
    /// `distance`, or without end) is free and 0 where a triangle lies on
    /// it; lanes not in `lit` are 1 without a ray. The lanes of a block are
    /// neighbouring points and one light: their rays walk the hierarchy
    /// together ([`Packet`]), each lane testing only the boxes and
    /// triangles its own walk would reach, so each lane's answer is the
    /// single ray's.
    #[inline(always)]
    pub fn visibility<T: Lanes>(&self, p: V3<T>, l: V3<T>, distance: Option<T>, lit: T::Mask) -> T {
        let bits = T::mask_bits(lit);
        if bits == 0 {
            return T::splat(1.0);
        }
        if T::LANES == 1 {
            // The scalar twin: its one ray.
            let (origin, dir) =
                (Vec3::new(p.x.lane(0), p.y.lane(0), p.z.lane(0)), Vec3::new(l.x.lane(0), l.y.lane(0), l.z.lane(0)));
            let blocked = self.segment_blocked(origin, dir, distance.map_or(f32::INFINITY, |d| d.lane(0)));
            return T::splat(if blocked { 0.0 } else { 1.0 });
        }
        let packet = Packet::new(
            |i| {
                let origin = Vec3::new(p.x.lane(i), p.y.lane(i), p.z.lane(i));
                let dir = Vec3::new(l.x.lane(i), l.y.lane(i), l.z.lane(i));
                (origin, dir, distance.map_or(f32::INFINITY, |d| d.lane(i)))
            },
            T::LANES,
        );
        let blocked = self.blocked_lanes(&packet, bits);
        T::from_lanes(|i| if blocked >> i & 1 == 1 { 0.0 } else { 1.0 })
    }

    /// The lanes of `active` (bit `i`: lane `i`) whose ray in `rays` is
    /// blocked: one walk of the hierarchy for all of them. A node is
    /// visited for the lanes whose rays meet its box and that of every node
    /// above it (the masks travel with the stack), a leaf's triangles are
    /// tested for those lanes not yet blocked, and the walk ends when every
    /// lane is.
    #[inline(never)]
    fn blocked_lanes(&self, rays: &Packet, active: u32) -> u32 {
        if self.triangles.is_empty() {
            return 0;
        }
        let mut blocked = 0u32;
        let mut stack = [(0u32, 0u32); MAX_DEPTH + 2];
        stack[0] = (0, active);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (index, mask) = stack[top];
            let mask = mask & !blocked;
            if mask == 0 {
                continue;
            }
            let node = &self.nodes[index as usize];
            let mask = rays.meet_box(node) & mask;
            if mask == 0 {
                continue;
            }
            if node.count == 0 {
                stack[top] = (node.first, mask);
                stack[top + 1] = (node.first + 1, mask);
                top += 2;
                continue;
            }
            let first = node.first as usize;
            for tri in &self.triangles[first..first + node.count as usize] {
                let mut open = mask & !blocked;
                while open != 0 {
                    let i = open.trailing_zeros() as usize;
                    open &= open - 1;
                    if hits(tri, rays.origin(i), rays.dir(i), rays.t_min[i], rays.t_max[i]) {
                        blocked |= 1 << i;
                    }
                }
                if mask & !blocked == 0 {
                    break;
                }
            }
            if active & !blocked == 0 {
                break;
            }
        }
        blocked
    }

    /// Whether the segment from `origin` towards unit `dir` up to `t_max`
    /// is blocked, leaving `origin` at [`ray_offset`] and stopping as much
    /// short of `t_max` (a light's position is no surface).
    pub fn segment_blocked(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        let (t_min, t_max) = segment(origin, t_max);
        self.occluded(origin, dir, t_min, t_max)
    }
}

/// Up to 16 shadow rays, one per lane, in columns: what [`Occluders::blocked_lanes`]
/// walks the hierarchy with.
struct Packet {
    o: [[f32; 16]; 3],
    d: [[f32; 16]; 3],
    inv: [[f32; 16]; 3],
    t_min: [f32; 16],
    t_max: [f32; 16],
}

impl Packet {
    /// The rays of lanes `0..lanes`: `ray(i)` is lane `i`'s origin, unit
    /// direction and distance to the light; the rest never meet a box.
    #[inline(always)]
    fn new(ray: impl Fn(usize) -> (Vec3, Vec3, f32), lanes: usize) -> Packet {
        let mut p =
            Packet { o: [[0.0; 16]; 3], d: [[0.0; 16]; 3], inv: [[0.0; 16]; 3], t_min: [1.0; 16], t_max: [0.0; 16] };
        for i in 0..lanes.min(16) {
            let (origin, dir, distance) = ray(i);
            let (t_min, t_max) = segment(origin, distance);
            let inv = dir.recip();
            for axis in 0..3 {
                p.o[axis][i] = origin[axis];
                p.d[axis][i] = dir[axis];
                p.inv[axis][i] = inv[axis];
            }
            (p.t_min[i], p.t_max[i]) = (t_min, t_max);
        }
        p
    }

    #[inline(always)]
    fn origin(&self, i: usize) -> Vec3 {
        Vec3::new(self.o[0][i], self.o[1][i], self.o[2][i])
    }

    #[inline(always)]
    fn dir(&self, i: usize) -> Vec3 {
        Vec3::new(self.d[0][i], self.d[1][i], self.d[2][i])
    }

    /// The lanes whose ray meets `node`'s box within its segment: the
    /// single ray's slab test of [`Occluders::any_hit`], the same
    /// operations in the same order (so the same answer, NaN included),
    /// for every lane at once.
    #[inline(always)]
    fn meet_box(&self, node: &Node) -> u32 {
        let mut bits = 0u32;
        for i in 0..16 {
            let slab = |axis: usize| {
                let t0 = (node.min[axis] - self.o[axis][i]) * self.inv[axis][i];
                let t1 = (node.max[axis] - self.o[axis][i]) * self.inv[axis][i];
                (t0.min(t1), t0.max(t1))
            };
            let ((n0, f0), (n1, f1), (n2, f2)) = (slab(0), slab(1), slab(2));
            let near = n0.max(n1.max(n2)).max(self.t_min[i]);
            let far = f0.min(f1.min(f2)).min(self.t_max[i]);
            // Visited unless near > far (a NaN visits, as in any_hit).
            let visited = near.partial_cmp(&far) != Some(std::cmp::Ordering::Greater);
            bits |= u32::from(visited) << i;
        }
        bits
    }
}

/// The part `(t_min, t_max)` of a shadow ray from `origin` to a light at
/// `distance` that is tested: [`ray_offset`] off both ends.
#[inline]
fn segment(origin: Vec3, distance: f32) -> (f32, f32) {
    let eps = ray_offset(origin);
    (eps, distance - eps)
}

/// How far along its ray a shadow ray starts: `2^-13` of the larger of 1 and
/// the point's largest coordinate (Mitsuba 3 offsets by about `1.5e3` ulps
/// of that size, `8.9e-5`; this is `1.2e-4`).
#[inline]
pub fn ray_offset(p: Vec3) -> f32 {
    p.abs().max_element().max(1.0) * (1.0 / 8192.0)
}

/// The Möller-Trumbore test: whether the ray meets `tri` at `t` in
/// `(t_min, t_max)`.
#[inline(always)]
fn hits(tri: &Triangle, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> bool {
    let p = dir.cross(tri.e2);
    let det = tri.e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return false;
    }
    let inv = 1.0 / det;
    let s = origin - tri.v0;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = s.cross(tri.e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let t = tri.e2.dot(q) * inv;
    t > t_min && t < t_max
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Triangles made by hand: a unit square at z = 0 (two triangles) and a
    /// small one at z = 1 over the point (0.25, 0.25).
    fn scene() -> Occluders {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.2, 0.2, 1.0),
            Vec3::new(0.4, 0.2, 1.0),
            Vec3::new(0.2, 0.4, 1.0),
        ];
        Occluders::new(&positions, &[[0, 1, 2], [0, 2, 3], [4, 5, 6]])
    }

    #[test]
    fn rays_hit_what_lies_on_them_and_nothing_else() {
        let o = scene();
        let up = Vec3::Z;
        // From below the square, straight up: the square is at t = 1.
        assert!(o.occluded(Vec3::new(0.5, 0.5, -1.0), up, 0.0, 2.0));
        assert!(!o.occluded(Vec3::new(0.5, 0.5, -1.0), up, 0.0, 0.99));
        // Beside the square.
        assert!(!o.occluded(Vec3::new(1.5, 0.5, -1.0), up, 0.0, 10.0));
        // On the square, under the small triangle: shadowed; beside it: not.
        assert!(o.segment_blocked(Vec3::new(0.25, 0.25, 0.0), up, 5.0));
        assert!(!o.segment_blocked(Vec3::new(0.75, 0.75, 0.0), up, 5.0));
        // Towards a light below the small triangle: free.
        assert!(!o.segment_blocked(Vec3::new(0.25, 0.25, 0.0), up, 0.5));
        // A slanted ray from (0.9, 0.9, 0) towards (0.25, 0.25, 1): through
        // the small triangle's interior (at z = 1, (0.25, 0.25) is inside it).
        let d = (Vec3::new(0.25, 0.25, 1.0) - Vec3::new(0.9, 0.9, 0.0)).normalize();
        assert!(o.segment_blocked(Vec3::new(0.9, 0.9, 0.0), d, 10.0));
    }

    #[test]
    fn degenerate_triangles_never_occlude() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        let o = Occluders::new(&p, &[[0, 1, 2]]);
        assert!(o.is_empty());
        assert!(!o.occluded(Vec3::new(1.0, 0.0, -1.0), Vec3::Z, 0.0, 10.0));
    }

    /// The hierarchy answers as testing every triangle does, on a random
    /// soup of many triangles (the tree's splits, leaves and slab tests are
    /// what is under test; the triangle test is the same).
    #[test]
    fn the_hierarchy_agrees_with_testing_every_triangle() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for t in 0..2000u32 {
            let c = Vec3::new(next(), next(), next()) * 10.0;
            for _ in 0..3 {
                positions.push(c + Vec3::new(next(), next(), next()) - 0.5);
            }
            triangles.push([3 * t, 3 * t + 1, 3 * t + 2]);
        }
        let o = Occluders::new(&positions, &triangles);
        let brute: Vec<Triangle> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i as usize]);
                Triangle { v0: a, e1: b - a, e2: c - a }
            })
            .collect();
        let mut blocked = 0;
        for _ in 0..3000 {
            let origin = Vec3::new(next(), next(), next()) * 12.0 - 1.0;
            let dir = (Vec3::new(next(), next(), next()) - 0.5).normalize();
            let t_max = next() * 8.0;
            let want = brute.iter().any(|tri| hits(tri, origin, dir, 0.0, t_max));
            assert_eq!(o.occluded(origin, dir, 0.0, t_max), want, "origin {origin} dir {dir} t_max {t_max}");
            blocked += usize::from(want);
        }
        // Both answers are common, so both were tested.
        assert!(blocked > 300 && blocked < 2700, "{blocked} of 3000 blocked");

        // Packets of 8 and 16 lanes, coherent (neighbouring points, one
        // light) and not (random points and lights), some lanes not lit:
        // each lane answers as its single ray does.
        use crate::wide::{f32x8, F32x16};
        let mut blocked = 0;
        for round in 0..400 {
            let light = Vec3::new(next(), next(), next()) * 12.0 - 1.0;
            let base = Vec3::new(next(), next(), next()) * 12.0 - 1.0;
            let points: [Vec3; 16] = std::array::from_fn(|i| {
                if round % 2 == 0 {
                    base + Vec3::new(i as f32 * 0.05, (i / 4) as f32 * 0.05, 0.0)
                } else {
                    Vec3::new(next(), next(), next()) * 12.0 - 1.0
                }
            });
            let rays: [(Vec3, f32); 16] = std::array::from_fn(|i| {
                let d = light - points[i];
                (d.normalize(), d.length())
            });
            let lit_bits = (next() * 65536.0) as u32 | 1;
            let want: [f32; 16] = std::array::from_fn(|i| {
                let (l, r) = rays[i];
                if lit_bits >> i & 1 == 0 || !o.segment_blocked(points[i], l, r) {
                    1.0
                } else {
                    0.0
                }
            });
            blocked += want.iter().filter(|v| **v == 0.0).count();
            let lanes16 = |f: &dyn Fn(usize) -> f32| F32x16::<f32x8>::from_lanes(f);
            let p = V3 { x: lanes16(&|i| points[i].x), y: lanes16(&|i| points[i].y), z: lanes16(&|i| points[i].z) };
            let l = V3 { x: lanes16(&|i| rays[i].0.x), y: lanes16(&|i| rays[i].0.y), z: lanes16(&|i| rays[i].0.z) };
            let d = lanes16(&|i| rays[i].1);
            let v = o.visibility(p, l, Some(d), <F32x16<f32x8> as Lanes>::mask_from_bits(lit_bits));
            for (i, w) in want.iter().enumerate() {
                assert_eq!(v.lane(i), *w, "round {round} lane {i}");
            }
            let lanes8 = |f: &dyn Fn(usize) -> f32| <f32x8 as Lanes>::from_lanes(f);
            let p = V3 { x: lanes8(&|i| points[i].x), y: lanes8(&|i| points[i].y), z: lanes8(&|i| points[i].z) };
            let l = V3 { x: lanes8(&|i| rays[i].0.x), y: lanes8(&|i| rays[i].0.y), z: lanes8(&|i| rays[i].0.z) };
            let v = o.visibility(p, l, Some(lanes8(&|i| rays[i].1)), <f32x8 as Lanes>::mask_from_bits(lit_bits & 0xff));
            for (i, w) in want.iter().enumerate().take(8) {
                assert_eq!(v.lane(i), *w, "round {round} lane {i} of 8");
            }
        }
        assert!(blocked > 500, "{blocked}");
    }

    /// Eight lanes answer as eight single rays do, lane by lane.
    #[test]
    fn eight_lanes_agree_with_single_rays() {
        use crate::wide::f32x8;
        let o = scene();
        for row in 0..16 {
            let y = row as f32 / 16.0;
            let xs: [f32; 8] = std::array::from_fn(|i| 0.1 + i as f32 * 0.05);
            let p = V3 { x: f32x8::from(xs), y: f32x8::splat(y), z: f32x8::splat(0.0) };
            let l = V3 { x: f32x8::splat(0.0), y: f32x8::splat(0.0), z: f32x8::splat(1.0) };
            let lit = <f32x8 as Lanes>::mask_from_bits(0b1011_1111);
            let v = o.visibility(p, l, None, lit).to_array();
            for (i, &x) in xs.iter().enumerate() {
                let want =
                    if i == 6 || !o.segment_blocked(Vec3::new(x, y, 0.0), Vec3::Z, f32::INFINITY) { 1.0 } else { 0.0 };
                assert_eq!(v[i], want, "lane {i} at ({x}, {y})");
            }
        }
    }

    #[test]
    fn lanes_trace_only_where_lit() {
        let o = scene();
        let at = |x: f32, y: f32| V3 { x, y, z: 0.0f32 };
        let up = V3 { x: 0.0f32, y: 0.0, z: 1.0 };
        assert_eq!(o.visibility(at(0.25, 0.25), up, None, true), 0.0);
        assert_eq!(o.visibility(at(0.25, 0.25), up, None, false), 1.0);
        assert_eq!(o.visibility(at(0.75, 0.75), up, Some(5.0), true), 1.0);
    }
}
