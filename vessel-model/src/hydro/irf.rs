//! Radiation memory: the retardation kernel K(t) of Cummins' equation from the frequency-dependent
//! damping B(ω), and its convolution with past body-frame velocities.
//!
//!   K(t) = (2/π) ∫₀^∞ B(ω) cos(ωt) dω          (B(0) = 0; B linear between data points)
//!   A(ω) = A(∞) − (1/ω) ∫₀^∞ K(t) sin(ωt) dt,  so A(0) = A(∞) − ∫₀^∞ t K(t) dt
//!
//! The integral over ω is done exactly for the piecewise-linear B, so it stays right for any t
//! (a trapezoid rule on the data grid aliases beyond t ≈ π/Δω). A finite frequency grid still
//! leaves a spurious tail (period 2π/Δω) that makes ∫ t K dt, and so A(0), swing by ±10 % with
//! the cutoff Tc; a light Hann taper over the last part of the window (default: its second
//! half) removes the swing: A(0) within 2.3 % in all six DOFs for any Tc ≥ 40 s on the bundled
//! tanker. (A heavy Gaussian window over the whole kernel distorts the response: see
//! docs/hydrodynamics.md.)

use nalgebra::Matrix6;

use super::HydroDatabase;

/// K(t) sampled every `dt_s` from 0 to the cutoff, with the couplings that matter.
#[derive(Debug, Clone)]
pub struct RetardationKernel {
    pub dt_s: f64,
    pub samples: Vec<Matrix6<f64>>,
    /// (i, j) entries whose kernel is not negligible (others are skipped in the convolution).
    pub pairs: Vec<(usize, usize)>,
}

/// ∫_{w0}^{w1} (b0 + s(ω − w0)) cos(ωt) dω, exactly.
fn segment(w0: f64, w1: f64, b0: f64, b1: f64, t: f64) -> f64 {
    if t == 0.0 {
        return 0.5 * (b0 + b1) * (w1 - w0);
    }
    let s = (b1 - b0) / (w1 - w0);
    let f = |w: f64, b: f64| b * (w * t).sin() / t + s * (w * t).cos() / (t * t);
    f(w1, b1) - f(w0, b0)
}

impl RetardationKernel {
    /// K on [0, `cutoff_s`] every `dt_s`, with a Hann taper over the last `taper_fraction` of
    /// the window (0 = plain truncation).
    pub fn from_damping(db: &HydroDatabase, cutoff_s: f64, taper_fraction: f64, dt_s: f64) -> Self {
        let taper_start = cutoff_s * (1.0 - taper_fraction.clamp(0.0, 1.0));
        let n = (cutoff_s / dt_s).round() as usize;
        // Frequencies with B(0) = 0 in front.
        let mut w = vec![0.0];
        w.extend(&db.omegas);
        let mut b = vec![Matrix6::zeros()];
        b.extend(&db.damping);
        let samples: Vec<Matrix6<f64>> = (0..=n)
            .map(|k| {
                let t = k as f64 * dt_s;
                let taper = if t > taper_start && cutoff_s > taper_start {
                    0.5 * (1.0
                        + (std::f64::consts::PI * (t - taper_start) / (cutoff_s - taper_start))
                            .cos())
                } else {
                    1.0
                };
                Matrix6::from_fn(|i, j| {
                    let mut sum = 0.0;
                    for m in 0..w.len() - 1 {
                        sum += segment(w[m], w[m + 1], b[m][(i, j)], b[m + 1][(i, j)], t);
                    }
                    sum * 2.0 / std::f64::consts::PI * taper
                })
            })
            .collect();
        let peak = |i: usize, j: usize| samples.iter().map(|m| m[(i, j)].abs()).fold(0.0, f64::max);
        let mut pairs = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                let scale = (peak(i, i) * peak(j, j)).sqrt();
                // Couplings zero by the hull's symmetry come out of the BEM at round-off level;
                // 0.1 % of the geometric mean of the diagonals separates them cleanly.
                if peak(i, j) > 1e-3 * scale && peak(i, j) > 0.0 {
                    pairs.push((i, j));
                }
            }
        }
        Self {
            dt_s,
            samples,
            pairs,
        }
    }

    /// A(0) implied by the kernel: A(∞) − ∫ t K(t) dt (trapezoid).
    pub fn zero_frequency_added_mass(&self, a_inf: &Matrix6<f64>) -> Matrix6<f64> {
        let mut integral = Matrix6::zeros();
        let n = self.samples.len();
        for (k, m) in self.samples.iter().enumerate() {
            let w = if k == 0 || k == n - 1 { 0.5 } else { 1.0 };
            integral += m * (k as f64 * self.dt_s) * w * self.dt_s;
        }
        a_inf - integral
    }

    /// B(ω) implied by the kernel: ∫ K(t) cos(ωt) dt (trapezoid), to check the transform.
    pub fn damping_at(&self, w: f64) -> Matrix6<f64> {
        let mut sum = Matrix6::zeros();
        let n = self.samples.len();
        for (k, m) in self.samples.iter().enumerate() {
            let wt = if k == 0 || k == n - 1 { 0.5 } else { 1.0 };
            sum += m * ((k as f64 * self.dt_s * w).cos() * wt * self.dt_s);
        }
        sum
    }
}

/// Dot product with four independent sums, so the compiler can keep several lanes busy.
#[cfg(test)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    acc[0] + acc[1] + acc[2] + acc[3] + tail
}

/// `K` dot products of `a[q]` with one `b`, each summed exactly as [`dot`] sums it (four lanes
/// over chunks of four, then the tail), so the results are the same bits. Doing several at
/// once shares the loads of `b` and runs `4 K` independent sums instead of one chain of four:
/// the single dot product is bound by the latency of its additions.
fn dots<const K: usize>(a: [&[f64]; K], b: &[f64]) -> [f64; K] {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        return unsafe { dots_avx(a, b) };
    }
    dots_portable(a, b)
}

/// [`dots_portable`] with AVX: each product's four sums are one 256-bit register, with the
/// same operations in the same order (a multiply, then an add: no fused multiply-add), so the
/// same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn dots_avx<const K: usize>(a: [&[f64]; K], b: &[f64]) -> [f64; K] {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let n = b.len();
    let full = n / 4 * 4;
    for x in &a {
        assert_eq!(x.len(), n, "kernel and history lengths");
    }
    let mut acc = [_mm256_setzero_pd(); K];
    let mut c = 0;
    while c < full {
        // SAFETY: c + 4 <= full <= n, the length of b and of every a[q] (asserted above).
        unsafe {
            let y = _mm256_loadu_pd(b.as_ptr().add(c));
            for q in 0..K {
                let x = _mm256_loadu_pd(a[q].as_ptr().add(c));
                acc[q] = _mm256_add_pd(acc[q], _mm256_mul_pd(x, y));
            }
        }
        c += 4;
    }
    std::array::from_fn(|q| {
        let mut lanes = [0.0f64; 4];
        // SAFETY: lanes holds four f64.
        unsafe { _mm256_storeu_pd(lanes.as_mut_ptr(), acc[q]) };
        let tail: f64 = a[q][full..]
            .iter()
            .zip(&b[full..])
            .map(|(x, y)| x * y)
            .sum();
        lanes[0] + lanes[1] + lanes[2] + lanes[3] + tail
    })
}

#[inline(always)]
fn dots_portable<const K: usize>(a: [&[f64]; K], b: &[f64]) -> [f64; K] {
    let n = b.len();
    let full = n / 4 * 4;
    for x in &a {
        assert_eq!(x.len(), n, "kernel and history lengths");
    }
    let mut acc = [[0.0f64; 4]; K];
    let mut c = 0;
    while c < full {
        let y = &b[c..c + 4];
        for q in 0..K {
            let x = &a[q][c..c + 4];
            for k in 0..4 {
                acc[q][k] += x[k] * y[k];
            }
        }
        c += 4;
    }
    std::array::from_fn(|q| {
        let tail: f64 = a[q][full..]
            .iter()
            .zip(&b[full..])
            .map(|(x, y)| x * y)
            .sum();
        acc[q][0] + acc[q][1] + acc[q][2] + acc[q][3] + tail
    })
}

/// The past body-frame velocities and the memory force they cause.
///
/// Each velocity component is kept in a ring written twice (at p and p + n), so the last n
/// samples are always one contiguous slice and the convolution is a plain dot product.
#[derive(Clone)]
pub struct Memory {
    kernel: RetardationKernel,
    /// Per pair: Δt·w_k·K_ij(kΔt) for k = n−1 … 1 (oldest first), trapezoid weights w_k.
    pair_kernels: Vec<Vec<f64>>,
    /// The pairs in blocks of up to four that convolve the same velocity component:
    /// (component j, pair indices, how many of them are used).
    blocks: Vec<(usize, [usize; 4], usize)>,
    history: [Vec<f64>; 6],
    /// Index of the most recent sample in the first half of each ring.
    pos: usize,
    n: usize,
}

impl Memory {
    pub fn new(kernel: RetardationKernel) -> Self {
        let n = kernel.samples.len();
        let dt = kernel.dt_s;
        let pair_kernels = kernel
            .pairs
            .iter()
            .map(|&(i, j)| {
                (1..n)
                    .rev()
                    .map(|k| dt * if k == n - 1 { 0.5 } else { 1.0 } * kernel.samples[k][(i, j)])
                    .collect()
            })
            .collect();
        let mut blocks: Vec<(usize, [usize; 4], usize)> = Vec::new();
        for j in 0..6 {
            for (p, _) in kernel
                .pairs
                .iter()
                .enumerate()
                .filter(|(_, pair)| pair.1 == j)
            {
                match blocks.last_mut() {
                    Some((bj, ps, used)) if *bj == j && *used < 4 => {
                        ps[*used] = p;
                        *used += 1;
                    }
                    _ => blocks.push((j, [p, 0, 0, 0], 1)),
                }
            }
        }
        let history = std::array::from_fn(|_| vec![0.0; 2 * n]);
        Self {
            kernel,
            pair_kernels,
            blocks,
            history,
            pos: 0,
            n,
        }
    }

    pub fn kernel(&self) -> &RetardationKernel {
        &self.kernel
    }

    /// ½·Δt·K(0): the part of the trapezoid convolution that acts on the current velocity
    /// (treated as an instantaneous damping by the integrator).
    pub fn instantaneous_damping(&self) -> Matrix6<f64> {
        self.kernel.samples[0] * (0.5 * self.kernel.dt_s)
    }

    /// μ from past velocities only: Δt [Σ_{k=1}^{N−1} K(kΔt) ν(t − kΔt) + ½ K(NΔt) ν(t − NΔt)],
    /// the newest stored sample being ν(t) itself (its ½K(0) share is [`Self::instantaneous_damping`]).
    pub fn past_force(&self) -> [f64; 6] {
        // Samples k = n−1 … 1 steps before the *next* push: slice from pos+1 to pos+n−1.
        let start = self.pos + 1;
        let mut per_pair = [0.0; 36];
        for &(j, ps, used) in &self.blocks {
            let past = &self.history[j][start..start + self.n - 1];
            let k = |q: usize| self.pair_kernels[ps[q]].as_slice();
            match used {
                4 => {
                    let d = dots([k(0), k(1), k(2), k(3)], past);
                    (0..4).for_each(|q| per_pair[ps[q]] = d[q]);
                }
                3 => {
                    let d = dots([k(0), k(1), k(2)], past);
                    (0..3).for_each(|q| per_pair[ps[q]] = d[q]);
                }
                2 => {
                    let d = dots([k(0), k(1)], past);
                    (0..2).for_each(|q| per_pair[ps[q]] = d[q]);
                }
                _ => per_pair[ps[0]] = dots([k(0)], past)[0],
            }
        }
        // Summed into μ in the pairs' order, as one dot product after the other would be.
        let mut mu = [0.0; 6];
        for (p, &(i, _)) in self.kernel.pairs.iter().enumerate() {
            mu[i] += per_pair[p];
        }
        mu
    }

    /// Records the velocity at the end of a step (it becomes "one step ago" for the next).
    pub fn push(&mut self, nu: [f64; 6]) {
        self.pos = (self.pos + 1) % self.n;
        for j in 0..6 {
            self.history[j][self.pos] = nu[j];
            self.history[j][self.pos + self.n] = nu[j];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{dot, dots};
    use shared_types::rng::SplitMix64;

    #[test]
    fn several_dot_products_at_once_give_the_bits_of_one_after_the_other() {
        let mut rng = SplitMix64::new(7);
        for n in [0usize, 1, 3, 4, 5, 17, 1200, 1203] {
            let mut v = || -> Vec<f64> {
                (0..n)
                    .map(|_| (rng.uniform() - 0.5) * 10f64.powi((rng.uniform() * 12.0) as i32 - 6))
                    .collect()
            };
            let (a, b, c, d, h) = (v(), v(), v(), v(), v());
            let one = [dot(&a, &h), dot(&b, &h), dot(&c, &h), dot(&d, &h)].map(f64::to_bits);
            let portable = super::dots_portable([&a[..], &b, &c, &d], &h).map(f64::to_bits);
            assert_eq!(portable, one, "n {n}");
            assert_eq!(
                dots([&a[..], &b, &c, &d], &h).map(f64::to_bits),
                one,
                "n {n}"
            );
            assert_eq!(
                dots([&a[..], &b, &c], &h).map(f64::to_bits),
                one[..3],
                "n {n}"
            );
            assert_eq!(dots([&a[..]], &h)[0].to_bits(), one[0], "n {n}");
        }
    }
}
