//! Fixed-length arrays that deserialize only from exactly that many
//! numbers. serde's own `[T; N]` stops reading after N elements, and some
//! formats (TOML among them) then drop the rest without a word: `position =
//! [0, 0, 0, 1]` would load as `[0, 0, 0]`. Use these with
//! `#[serde(deserialize_with = "quatvo_math::exact::array")]` (or
//! `option`, `rows`, `matrix` for the other shapes).

use serde::de::{Deserialize, Deserializer, Error};

fn fixed<E: Error, const N: usize>(v: Vec<f64>) -> Result<[f64; N], E> {
    let n = v.len();
    v.try_into()
        .map_err(|_| E::invalid_length(n, &format!("an array of exactly {N} numbers").as_str()))
}

/// `[f64; N]` from exactly N numbers.
pub fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    fixed(Vec::<f64>::deserialize(d)?)
}

/// `Option<[f64; N]>` from exactly N numbers (with `#[serde(default)]`,
/// a missing key is `None`).
pub fn option<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<[f64; N]>, D::Error> {
    array(d).map(Some)
}

/// `Vec<[f64; N]>`: rows of exactly N numbers each.
pub fn rows<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Vec<[f64; N]>, D::Error> {
    Vec::<Vec<f64>>::deserialize(d)?
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            fixed::<D::Error, N>(r).map_err(|e| D::Error::custom(format_args!("row {i}: {e}")))
        })
        .collect()
}

/// `Option<Vec<[f64; N]>>`: [`rows`] for an optional key.
pub fn option_rows<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<Vec<[f64; N]>>, D::Error> {
    rows(d).map(Some)
}

/// `[[f64; N]; N]`: N rows of exactly N numbers.
pub fn matrix<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[[f64; N]; N], D::Error> {
    let r: Vec<[f64; N]> = rows(d)?;
    let n = r.len();
    r.try_into()
        .map_err(|_| D::Error::invalid_length(n, &format!("exactly {N} rows").as_str()))
}
