//! DP capability numbers and their notation [2.1.2, 2.1.5]: a direction's number is the
//! highest Beaufort row it holds, provided it holds every lower one.

use std::fmt;

use serde::Serialize;
use shared_types::frames::wrap_to_pi;

use crate::beaufort::HIGHEST_NUMBER;

/// The number from the rows' results in order from Beaufort 1: the count of leading passes.
pub fn capability_number(holds: impl IntoIterator<Item = bool>) -> u8 {
    holds
        .into_iter()
        .take(usize::from(HIGHEST_NUMBER))
        .take_while(|h| *h)
        .count() as u8
}

/// Is `direction_deg` (from, relative to the bow) within ±30° of the bow, edges included?
pub fn within_bow_sector(direction_deg: f64) -> bool {
    wrap_to_pi(direction_deg.to_radians()).abs().to_degrees() <= 30.0 + 1e-9
}

/// `DP capability-LX(A, B, C, D)`: A, B intact (lowest within ±30° of the bow, lowest over
/// 360°), C, D the same for the worst-case single failure (None = NA: no redundancy groups).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Notation {
    pub level: u8,
    pub a: u8,
    pub b: u8,
    pub c: Option<u8>,
    pub d: Option<u8>,
}

fn bow_and_all(directions_deg: &[f64], numbers: &[u8]) -> (u8, u8) {
    let bow = directions_deg
        .iter()
        .zip(numbers)
        .filter(|(d, _)| within_bow_sector(**d))
        .map(|(_, n)| *n)
        .min()
        .unwrap_or(0);
    (bow, numbers.iter().copied().min().unwrap_or(0))
}

impl Notation {
    pub fn new(level: u8, directions_deg: &[f64], intact: &[u8], wcsf: Option<&[u8]>) -> Self {
        let (a, b) = bow_and_all(directions_deg, intact);
        let (c, d) = match wcsf {
            Some(w) => {
                let (c, d) = bow_and_all(directions_deg, w);
                (Some(c), Some(d))
            }
            None => (None, None),
        };
        Self { level, a, b, c, d }
    }
}

impl fmt::Display for Notation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let na = |v: Option<u8>| v.map(|n| n.to_string()).unwrap_or_else(|| "NA".into());
        write!(
            f,
            "DP capability-L{}({}, {}, {}, {})",
            self.level,
            self.a,
            self.b,
            na(self.c),
            na(self.d)
        )
    }
}

/// The combined worst-case single failure: per direction, the lowest number over the groups.
pub fn combined_wcsf(groups: &[Vec<u8>]) -> Option<Vec<u8>> {
    let first = groups.first()?;
    Some(
        (0..first.len())
            .map(|k| groups.iter().map(|g| g[k]).min().unwrap_or(0))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_number_counts_only_if_every_lower_one_holds() {
        assert_eq!(capability_number([true, true, false, true, true]), 2);
        assert_eq!(capability_number([false, true, true]), 0);
        assert_eq!(capability_number([true; 11]), 11);
        assert_eq!(capability_number([true; 14]), 11);
        assert_eq!(capability_number([]), 0);
    }

    #[test]
    fn notation_takes_the_bow_sector_and_the_lowest() {
        let dirs: Vec<f64> = (0..36).map(|k| 10.0 * k as f64).collect();
        let mut intact = vec![9u8; 36];
        intact[3] = 8; // 30°: inside the bow sector (edge included)
        intact[4] = 6; // 40°: outside
        intact[33] = 7; // 330°: inside
        let g1: Vec<u8> = (0..36).map(|k| if k == 18 { 2 } else { 5 }).collect();
        let g2 = vec![6u8; 36];
        let w = combined_wcsf(&[g1, g2]).unwrap();
        assert_eq!(w[18], 2);
        assert_eq!(w[0], 5);
        let n = Notation::new(1, &dirs, &intact, Some(&w));
        assert_eq!(n.to_string(), "DP capability-L1(7, 6, 5, 2)");
        assert_eq!(
            Notation::new(3, &dirs, &intact, None).to_string(),
            "DP capability-L3(7, 6, NA, NA)"
        );
        assert!(within_bow_sector(-30.0) && within_bow_sector(330.0) && !within_bow_sector(31.0));
    }
}
