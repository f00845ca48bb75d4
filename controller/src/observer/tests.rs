//! The estimators against a true low-frequency vessel simulated here (finer step, same model
//! form), with the cases the issue names: a pure wave-frequency motion is notched, a constant
//! bias is found, and a 10 s dropout is bridged by prediction.

use super::*;
use std::f64::consts::PI;

const H: f64 = 0.1;

/// The bundled tanker's low-frequency inertia (M_RB + A(0) of its BEM data; reference doc).
fn model() -> ObserverModel {
    ObserverModel::new([2.26e7, 4.16e7, 4.72e10], 21.357e6, 134.6).unwrap()
}

/// A 3-DOF vessel M ν̇ = −D ν + Rᵀ b + τ, η̇ = R ν, integrated at h / 20.
struct TrueVessel {
    eta: [f64; 3],
    nu: [f64; 3],
    inertia: [f64; 3],
    damping: [f64; 3],
}

impl TrueVessel {
    fn new(m: &ObserverModel, s: &ObserverSettings) -> Self {
        Self {
            eta: [0.0; 3],
            nu: [0.0; 3],
            inertia: m.inertia,
            damping: m.damping(&s.damping_time_constants_s),
        }
    }

    fn step(&mut self, bias_ned: [f64; 3], tau: [f64; 3]) {
        let n = 20;
        let dt = H / n as f64;
        for _ in 0..n {
            let b = to_body(self.eta[2], bias_ned);
            for k in 0..3 {
                self.nu[k] +=
                    dt * (-self.damping[k] * self.nu[k] + b[k] + tau[k]) / self.inertia[k];
            }
            let d = to_ned(self.eta[2], self.nu);
            for k in 0..3 {
                self.eta[k] += dt * d[k];
            }
        }
    }
}

fn kinds() -> [EstimatorKind; 2] {
    [EstimatorKind::Passive, EstimatorKind::Kalman]
}

#[test]
fn wave_frequency_motion_is_notched() {
    let s = ObserverSettings::defaults();
    let w0 = s.wave_omega_rad_s;
    let amp = [0.5, 0.5, 0.01];
    for kind in kinds() {
        let mut est = StateEstimator::new(model(), &s);
        let mut swing = [0.0f64; 3];
        let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
        for i in 0..6000 {
            let t = i as f64 * H;
            let y = [
                amp[0] * (w0 * t).sin(),
                amp[1] * (w0 * t + 1.0).sin(),
                0.3 + amp[2] * (w0 * t + 2.0).sin(),
            ];
            let e = est.update(kind, H, Some(&y), [0.0; 3], &s);
            if t > 300.0 {
                for k in 0..3 {
                    lo[k] = lo[k].min(e.eta[k]);
                    hi[k] = hi[k].max(e.eta[k]);
                }
            }
        }
        for k in 0..3 {
            swing[k] = (hi[k] - lo[k]) / (2.0 * amp[k]);
            assert!(
                swing[k] < 0.2,
                "{kind:?} DOF {k}: LF estimate swings {:.1} % of the WF input",
                100.0 * swing[k]
            );
        }
        println!("{kind:?}: LF estimate swing / WF input = {swing:?}");
    }
}

#[test]
fn a_constant_bias_is_found() {
    let s = ObserverSettings::defaults();
    // 150 kN towards north-east and 2 MN·m, held by thrust that exactly balances it, so the
    // vessel stays put and only the bias estimate can explain the thrust.
    let bias = [150e3 * (PI / 4.0).cos(), 150e3 * (PI / 4.0).sin(), 2e6];
    for kind in kinds() {
        let mut v = TrueVessel::new(&model(), &s);
        v.eta[2] = 0.4;
        let mut est = StateEstimator::new(model(), &s);
        let mut e = Estimate::default();
        for _ in 0..15_000 {
            let b_body = to_body(v.eta[2], bias);
            let tau = b_body.map(|x| -x);
            v.step(bias, tau);
            e = est.update(kind, H, Some(&v.eta), tau, &s);
        }
        for k in 0..3 {
            let err = (e.bias[k] - bias[k]).abs() / bias[k].abs();
            assert!(
                err < 0.05,
                "{kind:?} DOF {k}: bias {:.0} vs {:.0}",
                e.bias[k],
                bias[k]
            );
        }
        assert!(
            e.eta.iter().zip(&v.eta).all(|(a, b)| (a - b).abs() < 0.05),
            "{kind:?}: {:?} vs {:?}",
            e.eta,
            v.eta
        );
    }
}

#[test]
fn predicts_through_a_ten_second_dropout() {
    let s = ObserverSettings::defaults();
    let bias = [60e3, -40e3, 1e6];
    for kind in kinds() {
        let mut v = TrueVessel::new(&model(), &s);
        let mut est = StateEstimator::new(model(), &s);
        let tau_at = |t: f64| {
            [
                80e3 * (0.02 * t).sin(),
                50e3 * (0.015 * t).cos(),
                3e6 * (0.01 * t).sin(),
            ]
        };
        let mut t = 0.0;
        while t < 1500.0 {
            let tau = tau_at(t);
            v.step(bias, tau);
            est.update(kind, H, Some(&v.eta), tau, &s);
            t += H;
        }
        let mut worst = [0.0f64; 3];
        for _ in 0..100 {
            let tau = tau_at(t);
            v.step(bias, tau);
            let e = est.update(kind, H, None, tau, &s);
            for k in 0..2 {
                worst[k] = worst[k].max((e.eta[k] - v.eta[k]).abs());
            }
            worst[2] =
                worst[2].max(shared_types::frames::angle_difference(e.eta[2], v.eta[2]).abs());
            t += H;
        }
        println!("{kind:?}: dead-reckoning error after 10 s: {worst:?}");
        assert!(
            worst[0] < 0.1 && worst[1] < 0.1 && worst[2] < 0.1f64.to_radians(),
            "{kind:?}: {worst:?}"
        );
    }
}

#[test]
fn switching_estimators_keeps_the_estimate() {
    let s = ObserverSettings::defaults();
    let mut est = StateEstimator::new(model(), &s);
    let y = [3.0, -2.0, 0.2];
    let mut last = Estimate::default();
    for _ in 0..3000 {
        last = est.update(EstimatorKind::Passive, H, Some(&y), [0.0; 3], &s);
    }
    let next = est.update(EstimatorKind::Kalman, H, Some(&y), [0.0; 3], &s);
    for k in 0..3 {
        assert!(
            (next.eta[k] - last.eta[k]).abs() < 0.01,
            "{:?} vs {:?}",
            next.eta,
            last.eta
        );
    }
}

#[test]
fn adaptive_wave_frequency_finds_the_wave_period() {
    let mut s = ObserverSettings::defaults();
    s.adaptive_wave_omega = true;
    // The sea has Tp = 11 s; the parameter says 8 s. Irregular: a narrow band around ωp.
    let wp = 2.0 * PI / 11.0;
    let mut est = StateEstimator::new(model(), &s);
    let mut e = Estimate::default();
    for i in 0..30_000 {
        let t = i as f64 * H;
        let mut x = 0.0;
        for (j, f) in [0.9, 0.95, 1.0, 1.05, 1.12].iter().enumerate() {
            x += 0.2 * (wp * f * t + j as f64 * 1.7).sin();
        }
        e = est.update(
            EstimatorKind::Passive,
            H,
            Some(&[0.0, x, 0.0]),
            [0.0; 3],
            &s,
        );
    }
    let ratio = e.wave_omega_rad_s / wp;
    assert!(
        (ratio - 1.0).abs() < 0.25,
        "ω₀ estimate {:.3} vs ωp {:.3}",
        e.wave_omega_rad_s,
        wp
    );
}
