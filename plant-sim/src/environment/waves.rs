//! Irregular long-crested waves: a JONSWAP spectrum split into components with randomised
//! frequencies (one per band, so the sea does not repeat), their first-order loads from the
//! complex excitation coefficients, and the slowly varying drift by Newman's approximation.
//!
//!   S(ω) = α g² ω⁻⁵ exp(−5/4 (ω_p/ω)⁴) γ^exp(−(ω−ω_p)²/(2σ²ω_p²)),  α so that m₀ = H_s²/16
//!   ζ(t, x) = Σ a_k cos(ω_k t − k_k (x_N cos β + y_E sin β) + ε_k),  a_k = √(2 S(ω_k) Δω_k)
//!   F₁(t) = Σ a_k Re{X(ω_k, β − ψ) e^{iφ_k}}                   (e^{+iωt} convention)
//!   F₂(t) = (P₊² + Q₊²) − (P₋² + Q₋²),  P± = Σ_{D≷0} a_k √|D_k| cos φ_k, Q± likewise with sin
//!
//! Splitting the drift sum by the sign of D keeps its mean exactly Σ a_k² D_k = 2∫S D dω.
//! Coefficients are interpolated in heading on their real and imaginary parts, with wrap-around,
//! and the vessel's position enters the phase.

use nalgebra::Complex;
use shared_types::rng::SplitMix64;
use vessel_model::hydro::{heading_weights, HydroDatabase};

use super::WaveConditions;

pub fn jonswap_shape(w: f64, wp: f64, gamma: f64) -> f64 {
    if w <= 0.0 {
        return 0.0;
    }
    let sigma = if w <= wp { 0.07 } else { 0.09 };
    let r = (-(w - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp();
    w.powi(-5) * (-1.25 * (wp / w).powi(4)).exp() * gamma.powf(r)
}

/// A JONSWAP spectrum normalised to m₀ = H_s²/16 (by integration over 0 < ω < 10 ω_p).
#[derive(Debug, Clone, Copy)]
pub struct Jonswap {
    pub hs_m: f64,
    pub wp: f64,
    pub gamma: f64,
    scale: f64,
}

impl Jonswap {
    pub fn new(hs_m: f64, tp_s: f64, gamma: f64) -> Self {
        let wp = 2.0 * std::f64::consts::PI / tp_s;
        let n = 20_000;
        let dw = 10.0 * wp / n as f64;
        let m0: f64 = (1..n)
            .map(|i| jonswap_shape(i as f64 * dw, wp, gamma) * dw)
            .sum();
        let scale = if m0 > 0.0 {
            hs_m * hs_m / 16.0 / m0
        } else {
            0.0
        };
        Self {
            hs_m,
            wp,
            gamma,
            scale,
        }
    }

    pub fn density(&self, w: f64) -> f64 {
        self.scale * jonswap_shape(w, self.wp, self.gamma)
    }
}

struct Component {
    omega: f64,
    wavenumber: f64,
    amplitude: f64,
    phase: f64,
}

pub struct WaveField {
    components: Vec<Component>,
    /// Excitation per unit amplitude, heading-major (`[h · components + k]`): a step reads the
    /// two headings about the relative one, each a contiguous run over the components.
    excitation: Vec<[Complex<f64>; 6]>,
    /// Mean drift coefficients, heading-major over the drift headings.
    drift: Vec<[f64; 3]>,
    direction_rad: f64,
    headings: Vec<f64>,
    drift_headings: Vec<f64>,
    first_order: bool,
    with_drift: bool,
    pub spectrum: Jonswap,
    /// Frequency band the components cover (rad/s).
    pub band: (f64, f64),
}

/// Loads of one instant, in {b}.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WaveLoads {
    pub first_order: [f64; 6],
    /// Slowly varying drift [X, Y, N].
    pub drift: [f64; 3],
}

impl WaveField {
    pub fn new(c: &WaveConditions, db: &HydroDatabase) -> Self {
        let spectrum = Jonswap::new(c.hs_m, c.tp_s, c.gamma);
        let wp = spectrum.wp;
        let w_lo = (0.4 * wp).max(db.excitation_omegas[0]);
        let w_hi = (3.5 * wp).min(*db.excitation_omegas.last().unwrap());
        let n = c.components.max(1);
        let dw = (w_hi - w_lo) / n as f64;
        let mut rng = SplitMix64::new(c.seed);
        let components: Vec<Component> = (0..n)
            .map(|k| {
                let omega = w_lo + (k as f64 + rng.uniform()) * dw;
                Component {
                    omega,
                    wavenumber: omega * omega / db.g,
                    amplitude: (2.0 * spectrum.density(omega) * dw).sqrt(),
                    phase: 2.0 * std::f64::consts::PI * rng.uniform(),
                }
            })
            .collect();
        Self::with_components(
            components,
            c.direction_deg,
            c.first_order,
            c.drift,
            spectrum,
            (w_lo, w_hi),
            db,
        )
    }

    fn with_components(
        components: Vec<Component>,
        direction_deg: f64,
        first_order: bool,
        with_drift: bool,
        spectrum: Jonswap,
        band: (f64, f64),
        db: &HydroDatabase,
    ) -> Self {
        let per_component: Vec<_> = components
            .iter()
            .map(|k| (db.excitation_at(k.omega), db.drift_at(k.omega)))
            .collect();
        let (nh, nd) = (db.headings_rad.len(), db.drift_headings_rad.len());
        let excitation = (0..nh)
            .flat_map(|h| per_component.iter().map(move |(x, _)| x[h]))
            .collect();
        let drift = (0..nd)
            .flat_map(|h| per_component.iter().map(move |(_, d)| d[h]))
            .collect();
        Self {
            components,
            excitation,
            drift,
            direction_rad: direction_deg.to_radians(),
            headings: db.headings_rad.clone(),
            drift_headings: db.drift_headings_rad.clone(),
            first_order,
            with_drift,
            spectrum,
            band,
        }
    }

    /// A single regular wave (for response checks against the RAO).
    pub fn regular(amplitude_m: f64, omega: f64, direction_deg: f64, db: &HydroDatabase) -> Self {
        let c = Component {
            omega,
            wavenumber: omega * omega / db.g,
            amplitude: amplitude_m,
            phase: 0.0,
        };
        Self::with_components(
            vec![c],
            direction_deg,
            true,
            false,
            Jonswap::new(0.0, 10.0, 1.0),
            (omega, omega),
            db,
        )
    }

    pub fn direction_rad(&self) -> f64 {
        self.direction_rad
    }

    /// Zeroth spectral moment of the components: Σ a_k² / 2.
    pub fn component_m0(&self) -> f64 {
        self.components
            .iter()
            .map(|c| 0.5 * c.amplitude * c.amplitude)
            .sum()
    }

    /// Wave elevation at NED (x, y) and time t (s).
    pub fn elevation(&self, t: f64, x: f64, y: f64) -> f64 {
        let (s, c) = self.direction_rad.sin_cos();
        self.components
            .iter()
            .map(|k| k.amplitude * (k.omega * t - k.wavenumber * (x * c + y * s) + k.phase).cos())
            .sum()
    }

    /// Loads at time t on a vessel at NED (x, y) with heading ψ.
    pub fn loads(&self, t: f64, x: f64, y: f64, psi: f64) -> WaveLoads {
        let mut out = WaveLoads::default();
        let relative = self.direction_rad - psi;
        let (i, j, w) = heading_weights(&self.headings, relative);
        let (di, dj, dw) = heading_weights(&self.drift_headings, relative);
        let (s, c) = self.direction_rad.sin_cos();
        let (mut p_pos, mut q_pos, mut p_neg, mut q_neg) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
        let nc = self.components.len();
        let (xi, xj) = (
            &self.excitation[i * nc..(i + 1) * nc],
            &self.excitation[j * nc..(j + 1) * nc],
        );
        let (ddi, ddj) = if self.with_drift {
            (
                &self.drift[di * nc..(di + 1) * nc],
                &self.drift[dj * nc..(dj + 1) * nc],
            )
        } else {
            (&[][..], &[][..])
        };
        for (n, k) in self.components.iter().enumerate() {
            let phi = k.omega * t - k.wavenumber * (x * c + y * s) + k.phase;
            let (sp, cp) = phi.sin_cos();
            if self.first_order {
                for m in 0..6 {
                    let xr = xi[n][m] * (1.0 - w) + xj[n][m] * w;
                    out.first_order[m] += k.amplitude * (xr.re * cp - xr.im * sp);
                }
            }
            if self.with_drift {
                for m in 0..3 {
                    let d = ddi[n][m] * (1.0 - dw) + ddj[n][m] * dw;
                    let a = k.amplitude * d.abs().sqrt();
                    if d >= 0.0 {
                        p_pos[m] += a * cp;
                        q_pos[m] += a * sp;
                    } else {
                        p_neg[m] += a * cp;
                        q_neg[m] += a * sp;
                    }
                }
            }
        }
        for m in 0..3 {
            out.drift[m] = p_pos[m] * p_pos[m] + q_pos[m] * q_pos[m]
                - p_neg[m] * p_neg[m]
                - q_neg[m] * q_neg[m];
        }
        out
    }

    /// The mean drift 2∫S(ω)D(ω, β − ψ)dω over the components' band, by fine integration
    /// (independent of the component discretisation): what a long record must average to.
    pub fn spectral_mean_drift(&self, db: &HydroDatabase, psi: f64) -> [f64; 3] {
        let (di, dj, dw) = heading_weights(&self.drift_headings, self.direction_rad - psi);
        let n = 4000;
        let (lo, hi) = self.band;
        let h = (hi - lo) / n as f64;
        let mut out = [0.0; 3];
        for s in 0..=n {
            let w = lo + s as f64 * h;
            let d = db.drift_at(w);
            let weight = if s == 0 || s == n { 0.5 } else { 1.0 };
            for m in 0..3 {
                let dm = d[di][m] * (1.0 - dw) + d[dj][m] * dw;
                out[m] += 2.0 * self.spectrum.density(w) * dm * h * weight;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jonswap_is_normalised_and_peaks_at_wp() {
        let s = Jonswap::new(1.5, 8.0, 3.3);
        let n = 100_000;
        let dw = 10.0 * s.wp / n as f64;
        let m0: f64 = (1..n).map(|i| s.density(i as f64 * dw) * dw).sum();
        assert!((m0 - 1.5f64.powi(2) / 16.0).abs() < 1e-4 * m0);
        let peak = (1..n)
            .map(|i| i as f64 * dw)
            .max_by(|a, b| s.density(*a).total_cmp(&s.density(*b)))
            .unwrap();
        assert!((peak - s.wp).abs() < 0.01 * s.wp, "{peak} vs {}", s.wp);
    }
}
