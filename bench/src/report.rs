//! Figures as the bench prints and writes them.

use hdrhistogram::Histogram;
use serde::Serialize;

/// p50 / p99 / p99.9 / max (and mean) of a distribution, in µs.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Distribution {
    pub p50: f64,
    pub p99: f64,
    pub p999: f64,
    pub max: f64,
    pub mean: f64,
    pub count: u64,
}

impl Distribution {
    /// From a histogram of nanoseconds.
    pub fn from_ns(h: &Histogram<u64>) -> Self {
        let us = |v: u64| v as f64 / 1e3;
        Self {
            p50: us(h.value_at_quantile(0.5)),
            p99: us(h.value_at_quantile(0.99)),
            p999: us(h.value_at_quantile(0.999)),
            max: us(h.max()),
            mean: h.mean() / 1e3,
            count: h.len(),
        }
    }
}

/// The stability goal of a ratio measured over interleaved rounds: its spread (half the
/// interquartile range over the median) within ±this many percent.
pub const STABILITY_GOAL_PCT: f64 = 25.0;

/// One figure per round for each of four columns (p50, p99, p99.9, max), summed up over the
/// rounds: median, quartiles, range and the spread. A column's non-finite values are left out
/// (null when none is left).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct OverRounds {
    pub median: [f64; 4],
    pub q1: [f64; 4],
    pub q3: [f64; 4],
    pub min: [f64; 4],
    pub max: [f64; 4],
    /// Half the interquartile range over the median, in % (the ± printed beside the median).
    pub spread_pct: [f64; 4],
}

impl OverRounds {
    /// None without rounds.
    pub fn of(rows: &[[f64; 4]]) -> Option<Self> {
        if rows.is_empty() {
            return None;
        }
        let mut s = Self {
            median: [f64::NAN; 4],
            q1: [f64::NAN; 4],
            q3: [f64::NAN; 4],
            min: [f64::NAN; 4],
            max: [f64::NAN; 4],
            spread_pct: [f64::NAN; 4],
        };
        for k in 0..4 {
            let mut v: Vec<f64> = rows
                .iter()
                .map(|r| r[k])
                .filter(|x| x.is_finite())
                .collect();
            if v.is_empty() {
                continue;
            }
            v.sort_by(f64::total_cmp);
            s.median[k] = quantile(&v, 0.5);
            s.q1[k] = quantile(&v, 0.25);
            s.q3[k] = quantile(&v, 0.75);
            s.min[k] = v[0];
            s.max[k] = v[v.len() - 1];
            if s.median[k] > 0.0 {
                s.spread_pct[k] = 100.0 * (s.q3[k] - s.q1[k]) / (2.0 * s.median[k]);
            }
        }
        Some(s)
    }

    /// Whether the spreads of columns `cols` are all within [`STABILITY_GOAL_PCT`].
    pub fn stable(&self, cols: &[usize]) -> bool {
        cols.iter()
            .all(|&k| self.spread_pct[k].is_finite() && self.spread_pct[k] <= STABILITY_GOAL_PCT)
    }

    /// "±12 %" for column `k`.
    pub fn spread_cell(&self, k: usize) -> String {
        if self.spread_pct[k].is_finite() {
            format!("±{:.0} %", self.spread_pct[k])
        } else {
            "-".into()
        }
    }

    /// "0.91–1.30" for column `k`.
    pub fn range_cell(&self, k: usize) -> String {
        if self.min[k].is_finite() {
            format!("{:.2}–{:.2}", self.min[k], self.max[k])
        } else {
            "-".into()
        }
    }
}

/// Linear interpolation between the closest ranks of sorted `v` (not empty).
fn quantile(v: &[f64], q: f64) -> f64 {
    let pos = q * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// Ratio of each of `a`'s p50 / p99 / p99.9 / max to `b`'s (NaN where `b`'s is 0).
pub fn ratios(a: &Distribution, b: &Distribution) -> [f64; 4] {
    let r = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
    [
        r(a.p50, b.p50),
        r(a.p99, b.p99),
        r(a.p999, b.p999),
        r(a.max, b.max),
    ]
}

impl Distribution {
    /// p50, p99, p99.9, max.
    pub fn columns(&self) -> [f64; 4] {
        [self.p50, self.p99, self.p999, self.max]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn over_rounds_median_quartiles_spread() {
        let rows: Vec<[f64; 4]> = [1.0, 2.0, 3.0, 4.0, 5.0]
            .iter()
            .map(|&x| {
                [
                    x,
                    x * 2.0,
                    f64::NAN,
                    if x > 4.0 { f64::INFINITY } else { x },
                ]
            })
            .collect();
        let s = OverRounds::of(&rows).unwrap();
        assert_eq!(s.median[0], 3.0);
        assert_eq!((s.q1[0], s.q3[0]), (2.0, 4.0));
        assert_eq!((s.min[0], s.max[0]), (1.0, 5.0));
        assert!((s.spread_pct[0] - 100.0 / 3.0).abs() < 1e-9);
        assert_eq!(s.median[1], 6.0);
        assert!(s.median[2].is_nan() && s.spread_pct[2].is_nan());
        // The infinite value is left out: 1, 2, 3, 4.
        assert_eq!(s.median[3], 2.5);
        assert!(!s.stable(&[0]) && !s.stable(&[2]));
        assert!(OverRounds::of(&[]).is_none());
        let two = OverRounds::of(&[[1.0; 4], [1.2; 4]]).unwrap();
        assert!((two.median[0] - 1.1).abs() < 1e-12);
        assert!(two.stable(&[1, 2]), "{two:?}");
    }
}
