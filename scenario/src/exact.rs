//! Fixed-size arrays that refuse the wrong length in a TOML file.
//!
//! serde reads `[f64; N]` as a tuple of N, and toml 0.8 stops there: a longer array has its
//! tail dropped without a word (`weights = [1, 1, 1, 1, 7]` read as four ones). Every
//! fixed-size array of the file formats goes through [`array`] instead, with
//! `#[serde(deserialize_with = "crate::exact::array")]`, so a wrong length in either direction
//! is "invalid length 5, expected an array of length 4" at the field's path.

use serde::de::{Deserialize, Deserializer, Error};

/// An array of exactly N elements.
pub fn array<'de, D, T, const N: usize>(deserializer: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let items: Vec<T> = Vec::deserialize(deserializer)?;
    let len = items.len();
    items
        .try_into()
        .map_err(|_| D::Error::invalid_length(len, &format!("an array of length {N}").as_str()))
}

/// An array of exactly N arrays of exactly M elements (the control points of a segment).
pub fn arrays<'de, D, const N: usize, const M: usize>(
    deserializer: D,
) -> Result<[[f64; M]; N], D::Error>
where
    D: Deserializer<'de>,
{
    #[derive(serde::Deserialize)]
    struct Inner<const M: usize>(#[serde(deserialize_with = "array")] [f64; M]);
    let rows: [Inner<M>; N] = array(deserializer)?;
    Ok(rows.map(|r| r.0))
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    struct T {
        #[serde(deserialize_with = "super::array")]
        a: [f64; 3],
        #[serde(default, deserialize_with = "super::arrays")]
        p: [[f64; 2]; 2],
    }

    fn parse(text: &str) -> Result<T, String> {
        toml::from_str(text).map_err(|e| e.message().to_string())
    }

    #[test]
    fn right_lengths_read_and_wrong_ones_in_either_direction_are_refused() {
        let t = parse("a = [1, 2, 3]\np = [[1, 2], [3, 4]]").unwrap();
        assert_eq!(t.a, [1.0, 2.0, 3.0]);
        assert_eq!(t.p, [[1.0, 2.0], [3.0, 4.0]]);
        assert_eq!(
            parse("a = [1, 2, 3, 4]").unwrap_err(),
            "invalid length 4, expected an array of length 3"
        );
        assert_eq!(
            parse("a = [1, 2]").unwrap_err(),
            "invalid length 2, expected an array of length 3"
        );
        assert_eq!(
            parse("a = [1, 2, 3]\np = [[1, 2], [3, 4, 5]]").unwrap_err(),
            "invalid length 3, expected an array of length 2"
        );
        assert_eq!(parse("a = [1, 2, 3]").unwrap().p, [[0.0; 2]; 2]);
    }
}
