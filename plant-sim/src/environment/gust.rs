//! Wind gusts: the NPD (Norwegian Petroleum Directorate) spectrum of the longitudinal wind
//! speed, as given in API RP 2A-WSD and ISO 19901-1 (§ 6.3.3), the spectrum DNV-ST-0111 names
//! for Level 3 capability analyses:
//!
//!   S(f) = 320 (U₀/10)² (z/10)^0.45 / (1 + x^n)^(5/(3n))   [m²/s² per Hz]
//!   x = 172 f (z/10)^(2/3) (U₀/10)^(−3/4),   n = 0.468,
//!
//! U₀ the 1-hour mean speed at 10 m, z the height (10 m here), f in Hz. The gust is a sum of
//! cosines with seeded random phases and frequencies spread at random within equal bands from
//! 1/3600 Hz to 0.5 Hz (no repetition within a run), added to the mean speed along the mean
//! direction.

use shared_types::rng::SplitMix64;

const N_EXPONENT: f64 = 0.468;
/// Frequency band of the gust components (Hz).
pub const F_MIN_HZ: f64 = 1.0 / 3600.0;
pub const F_MAX_HZ: f64 = 0.5;

/// NPD spectral density (m²/s²/Hz) at `f_hz` for a 1-hour mean speed `u0` at height `z_m`.
pub fn npd_spectrum(u0: f64, z_m: f64, f_hz: f64) -> f64 {
    let x = 172.0 * f_hz * (z_m / 10.0).powf(2.0 / 3.0) * (u0 / 10.0).powf(-0.75);
    320.0 * (u0 / 10.0).powi(2) * (z_m / 10.0).powf(0.45)
        / (1.0 + x.powf(N_EXPONENT)).powf(5.0 / (3.0 * N_EXPONENT))
}

/// ∫ S df over [f0, f1] by fine (log-spaced) trapezoids: the variance the gust must have.
pub fn npd_variance(u0: f64, z_m: f64, f0: f64, f1: f64) -> f64 {
    let n = 20_000;
    let (l0, l1) = (f0.ln(), f1.ln());
    let mut sum = 0.0;
    let mut prev = (f0, npd_spectrum(u0, z_m, f0));
    for i in 1..=n {
        let f = (l0 + (l1 - l0) * i as f64 / n as f64).exp();
        let s = npd_spectrum(u0, z_m, f);
        sum += 0.5 * (s + prev.1) * (f - prev.0);
        prev = (f, s);
    }
    sum
}

struct Component {
    omega: f64,
    amplitude: f64,
    phase: f64,
}

/// One realisation of the gust about a mean speed.
pub struct Gust {
    components: Vec<Component>,
}

impl Gust {
    pub fn npd(mean_speed_m_s: f64, seed: u64, count: usize) -> Self {
        let mut rng = SplitMix64::new(seed ^ 0x6A09_E667_F3BC_C908);
        // Equal bands in log frequency, one component at a random frequency in each.
        let (l0, l1) = (F_MIN_HZ.ln(), F_MAX_HZ.ln());
        let components = (0..count)
            .map(|i| {
                let a = (l0 + (l1 - l0) * i as f64 / count as f64).exp();
                let b = (l0 + (l1 - l0) * (i + 1) as f64 / count as f64).exp();
                let f = a + (b - a) * rng.uniform();
                let s = npd_spectrum(mean_speed_m_s.max(0.1), 10.0, f);
                Component {
                    omega: 2.0 * std::f64::consts::PI * f,
                    amplitude: (2.0 * s * (b - a)).sqrt(),
                    phase: 2.0 * std::f64::consts::PI * rng.uniform(),
                }
            })
            .collect();
        Self { components }
    }

    /// Gust speed (m/s) at vessel time t, to add to the mean.
    pub fn speed(&self, t_s: f64) -> f64 {
        self.components
            .iter()
            .map(|c| c.amplitude * (c.omega * t_s + c.phase).cos())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectrum_matches_the_published_formula_at_a_hand_point() {
        // U0 = 10 m/s, z = 10 m, f = 0.01 Hz: x = 1.72, S = 320 / (1 + 1.72^0.468)^(5/1.404).
        let hand = 320.0 / (1.0f64 + 1.72f64.powf(0.468)).powf(5.0 / 1.404);
        assert!((npd_spectrum(10.0, 10.0, 0.01) - hand).abs() < 1e-9 * hand);
        // Low frequencies carry most of the energy: the density falls with f.
        assert!(npd_spectrum(10.0, 10.0, 0.001) > npd_spectrum(10.0, 10.0, 0.1));
    }

    #[test]
    fn a_long_realisation_has_the_spectral_variance() {
        // The variance of a 6 h series, against ∫S df computed independently of the components.
        let u0 = 15.0;
        let g = Gust::npd(u0, 7, 400);
        let dt = 0.5;
        let n = (6.0 * 3600.0 / dt) as usize;
        let (mut s1, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let v = g.speed(i as f64 * dt);
            s1 += v;
            s2 += v * v;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        let want = npd_variance(u0, 10.0, F_MIN_HZ, F_MAX_HZ);
        // Components with periods near the record length make any one record's variance
        // uncertain by several per cent; 15 % catches a wrong amplitude (× √2 is 100 %).
        assert!(
            (var / want - 1.0).abs() < 0.15,
            "variance {var:.3} vs ∫S df {want:.3}"
        );
        // NPD at 15 m/s: the turbulence intensity σ/U is of order 0.1.
        let ti = want.sqrt() / u0;
        assert!((0.05..0.2).contains(&ti), "turbulence intensity {ti:.3}");
    }
}
