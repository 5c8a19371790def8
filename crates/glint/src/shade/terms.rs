//! The four terms of the equation, kept apart so that what each contributes
//! can be seen (the term AOVs); the colour is their sum.

use glam::Vec3;

use crate::wide::isa::{kernel, F8Ops};
use crate::wide::{F32x16, Lanes, V3};

/// The four terms of the equation at one point; the colour is their sum
/// (before clamping).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Terms {
    /// `k_e`.
    pub emission: Vec3,
    /// `k_a A_global + sum_j att_j spot_j k_a A_j`.
    pub ambient: Vec3,
    /// `sum_j att_j spot_j B_j k_d D_j (N.L_j)`.
    pub diffuse: Vec3,
    /// `sum_j att_j spot_j B_j k_s S_j (N.H_j)+^n_s` (or `(R.V)+^n_s`).
    pub specular: Vec3,
}

impl Terms {
    /// The colour: the sum of the four terms, unclamped.
    #[inline]
    pub fn total(&self) -> Vec3 {
        self.emission + self.ambient + self.diffuse + self.specular
    }

    /// Every term multiplied by `s` (used by interpolation).
    #[inline]
    pub fn scale(&self, s: f32) -> Terms {
        Terms {
            emission: self.emission * s,
            ambient: self.ambient * s,
            diffuse: self.diffuse * s,
            specular: self.specular * s,
        }
    }

    /// Term-by-term sum.
    #[inline]
    pub fn add(&self, o: &Terms) -> Terms {
        Terms {
            emission: self.emission + o.emission,
            ambient: self.ambient + o.ambient,
            diffuse: self.diffuse + o.diffuse,
            specular: self.specular + o.specular,
        }
    }
}

/// The four terms of every lane.
#[derive(Debug, Clone, Copy)]
pub struct TermsLanes<T> {
    /// `k_e`.
    pub emission: V3<T>,
    /// The ambient terms.
    pub ambient: V3<T>,
    /// The diffuse terms.
    pub diffuse: V3<T>,
    /// The specular terms.
    pub specular: V3<T>,
}

impl TermsLanes<f32> {
    /// As [`Terms`].
    #[inline(always)]
    pub fn to_terms(self) -> Terms {
        Terms {
            emission: self.emission.to_vec3(),
            ambient: self.ambient.to_vec3(),
            diffuse: self.diffuse.to_vec3(),
            specular: self.specular.to_vec3(),
        }
    }
}

impl<T: Lanes> TermsLanes<T> {
    /// [`Terms::total`] clamped to [0, 1], lane by lane: the same additions
    /// in the same order and the same clamp as the scalar path, so the same
    /// bits.
    #[inline(always)]
    pub fn clamped_total(&self) -> V3<T> {
        let total = self.emission + self.ambient + self.diffuse + self.specular;
        let (zero, one) = (T::splat(0.0), T::splat(1.0));
        V3 { x: total.x.max(zero).min(one), y: total.y.max(zero).min(one), z: total.z.max(zero).min(one) }
    }
}

impl<H: Copy> TermsLanes<F32x16<H>> {
    /// Lanes 0 to 7 and 8 to 15.
    #[inline(always)]
    pub fn halves(&self) -> (TermsLanes<H>, TermsLanes<H>) {
        let (e0, e1) = self.emission.halves();
        let (a0, a1) = self.ambient.halves();
        let (d0, d1) = self.diffuse.halves();
        let (s0, s1) = self.specular.halves();
        (
            TermsLanes { emission: e0, ambient: a0, diffuse: d0, specular: s0 },
            TermsLanes { emission: e1, ambient: a1, diffuse: d1, specular: s1 },
        )
    }
}

impl<T: F8Ops> TermsLanes<T> {
    /// The eight lanes as scalar terms.
    #[inline(always)]
    pub fn unpack(&self) -> [Terms; 8] {
        let v = kernel(
            #[inline(always)]
            |c: &V3<T>| (c.x.to_array(), c.y.to_array(), c.z.to_array()),
        );
        let (e, a, d, s) = (v(&self.emission), v(&self.ambient), v(&self.diffuse), v(&self.specular));
        std::array::from_fn(|i| Terms {
            emission: Vec3::new(e.0[i], e.1[i], e.2[i]),
            ambient: Vec3::new(a.0[i], a.1[i], a.2[i]),
            diffuse: Vec3::new(d.0[i], d.1[i], d.2[i]),
            specular: Vec3::new(s.0[i], s.1[i], s.2[i]),
        })
    }
}

impl<T: Lanes> TermsLanes<T> {
    /// Per lane: `a` where `m`, else `b`.
    #[inline(always)]
    pub fn select(m: T::Mask, a: Self, b: Self) -> Self {
        TermsLanes {
            emission: V3::select(m, a.emission, b.emission),
            ambient: V3::select(m, a.ambient, b.ambient),
            diffuse: V3::select(m, a.diffuse, b.diffuse),
            specular: V3::select(m, a.specular, b.specular),
        }
    }
}
