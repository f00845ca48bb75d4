//! DNV-ST-0111 Table 2-1: the environment of each DP capability number (= Beaufort number).
//! Wind, waves and current are collinear; waves are Pierson-Moskowitz.

use serde::Serialize;

/// The highest DP capability number (Beaufort 12 gets none).
pub const HIGHEST_NUMBER: u8 = 11;

const WIND_M_S: [f64; 12] = [
    0.0, 1.5, 3.4, 5.4, 7.9, 10.7, 13.8, 17.1, 20.7, 24.4, 28.4, 32.6,
];
const HS_M: [f64; 12] = [0.0, 0.1, 0.4, 0.8, 1.3, 2.1, 3.1, 4.2, 5.7, 7.4, 9.5, 12.1];
/// Beaufort 0 has no waves (and no Tp in the table).
const TP_S: [f64; 12] = [
    0.0, 3.5, 4.5, 5.5, 6.5, 7.5, 8.5, 9.0, 10.0, 10.5, 11.5, 12.0,
];
const CURRENT_M_S: [f64; 12] = [
    0.0, 0.25, 0.50, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75,
];

/// Tp = 1.4049 Tz, fixed by the standard for the PM spectrum [3.1.3.3].
pub const TP_OVER_TZ: f64 = 1.4049;

/// One environment: mean wind at 10 m, significant wave height, peak period, current speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeaState {
    pub wind_m_s: f64,
    pub hs_m: f64,
    pub tp_s: f64,
    pub current_m_s: f64,
}

impl SeaState {
    /// The Table 2-1 row of DP capability number `number` (0–11).
    pub fn of_number(number: u8) -> SeaState {
        let n = usize::from(number.min(HIGHEST_NUMBER));
        SeaState {
            wind_m_s: WIND_M_S[n],
            hs_m: HS_M[n],
            tp_s: TP_S[n],
            current_m_s: CURRENT_M_S[n],
        }
    }

    /// Between two rows, every quantity linear in the wind speed (the standard does not say how
    /// a limiting wind speed between rows is found; this is Holdfast's choice, stated in the
    /// report). Clamped to the table.
    pub fn at_wind_speed(wind_m_s: f64) -> SeaState {
        let w = wind_m_s.clamp(0.0, WIND_M_S[11]);
        let n = (1..12).find(|&k| w <= WIND_M_S[k]).unwrap_or(11);
        let t = (w - WIND_M_S[n - 1]) / (WIND_M_S[n] - WIND_M_S[n - 1]);
        let lerp = |a: &[f64; 12]| a[n - 1] + t * (a[n] - a[n - 1]);
        // Tp of Beaufort 0 is not a period: below Beaufort 1 the waves keep row 1's period.
        let tp = if n == 1 { TP_S[1] } else { lerp(&TP_S) };
        SeaState {
            wind_m_s: w,
            hs_m: lerp(&HS_M),
            tp_s: tp,
            current_m_s: lerp(&CURRENT_M_S),
        }
    }

    /// Zero up-crossing period Tz = Tp / 1.4049 (s).
    pub fn tz_s(&self) -> f64 {
        self.tp_s / TP_OVER_TZ
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_and_interpolation() {
        let six = SeaState::of_number(6);
        assert_eq!(
            (six.wind_m_s, six.hs_m, six.tp_s, six.current_m_s),
            (13.8, 3.1, 8.5, 0.75)
        );
        assert_eq!(SeaState::at_wind_speed(13.8), six);
        let mid = SeaState::at_wind_speed(0.5 * (13.8 + 17.1));
        assert!((mid.hs_m - 3.65).abs() < 1e-12 && (mid.tp_s - 8.75).abs() < 1e-12);
        assert_eq!(SeaState::at_wind_speed(99.0), SeaState::of_number(11));
        assert_eq!(SeaState::at_wind_speed(0.75).tp_s, 3.5);
    }
}
