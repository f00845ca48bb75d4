//! Fixed-size arrays in config files, with their length checked.
//!
//! serde reads `[f64; N]` from the first N elements of a TOML array and ignores the rest, so
//! `cog_m = [0, 0, 1.5, 9]` would load silently. These readers refuse any other length.
//! Use them with `#[serde(deserialize_with = "…")]` on every fixed-size field of a config file.

use serde::de::{Deserialize, Deserializer, Error};

/// An array of exactly N elements.
pub fn array<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let v = Vec::<T>::deserialize(d)?;
    let n = v.len();
    v.try_into()
        .map_err(|_| D::Error::invalid_length(n, &format!("exactly {N} elements").as_str()))
}

/// A list of arrays of exactly N elements each (e.g. `[[from, to], …]`).
pub fn arrays<'de, D, T, const N: usize>(d: D) -> Result<Vec<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Ok(Vec::<Exact<T, N>>::deserialize(d)?
        .into_iter()
        .map(|e| e.0)
        .collect())
}

/// An N × M matrix given as N rows of M elements.
pub fn matrix<'de, D, T, const N: usize, const M: usize>(d: D) -> Result<[[T; M]; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let rows: [Exact<T, M>; N] = array(d)?;
    Ok(rows.map(|r| r.0))
}

/// An array read through [`array`], for nesting.
struct Exact<T, const N: usize>([T; N]);

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Exact<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        array(d).map(Exact)
    }
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    struct File {
        #[serde(deserialize_with = "super::array")]
        v: [f64; 3],
        #[serde(default, deserialize_with = "super::arrays")]
        pairs: Vec<[f64; 2]>,
    }

    #[test]
    fn only_the_exact_length_loads() {
        let ok: File = toml::from_str("v = [1.0, 2.0, 3.0]\npairs = [[1.0, 2.0]]").unwrap();
        assert_eq!(ok.v, [1.0, 2.0, 3.0]);
        assert_eq!(ok.pairs, vec![[1.0, 2.0]]);
        for bad in [
            "v = [1.0, 2.0, 3.0, 4.0]",
            "v = [1.0, 2.0]",
            "v = [1.0, 2.0, 3.0]\npairs = [[1.0, 2.0, 3.0]]",
        ] {
            let e = toml::from_str::<File>(bad).unwrap_err().to_string();
            assert!(
                e.contains("invalid length") && e.contains("exactly"),
                "{bad}: {e}"
            );
        }
    }
}
