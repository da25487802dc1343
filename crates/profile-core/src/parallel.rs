//! The one way the workspace chooses between rayon's pool and a serial loop.
//!
//! Every parallel algorithm of the workspace computes each piece (a strip, a track, an FFT
//! row) alone and combines the pieces in index order, so the result is the same bit for bit
//! whichever is chosen; the choice only decides where the pieces run.

use rayon::prelude::*;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Where the independent pieces of an algorithm run; the results are identical either way.
///
/// Serialised as the JSON boolean it replaces (`"parallel": true` for [`Parallelism::Rayon`]),
/// and read from that boolean or from the names `"serial"` and `"rayon"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Parallelism {
    /// One piece after the other on the calling thread.
    Serial,
    /// The pieces on rayon's global pool (the default).
    #[default]
    Rayon,
}

impl Parallelism {
    /// True for [`Parallelism::Rayon`].
    pub fn is_rayon(self) -> bool {
        self == Self::Rayon
    }

    /// `f(i)` for every `i` in `0..n`, collected in index order.
    pub fn map_range<T, F>(self, n: usize, f: F) -> Vec<T>
    where
        T: Send,
        F: Fn(usize) -> T + Sync + Send,
    {
        match self {
            Self::Serial => (0..n).map(f).collect(),
            Self::Rayon => (0..n).into_par_iter().map(f).collect(),
        }
    }

    /// `f(item)` for every item of `items`, collected in order.
    pub fn map_slice<'a, S, T, F>(self, items: &'a [S], f: F) -> Vec<T>
    where
        S: Sync,
        T: Send,
        F: Fn(&'a S) -> T + Sync + Send,
    {
        match self {
            Self::Serial => items.iter().map(f).collect(),
            Self::Rayon => items.par_iter().map(f).collect(),
        }
    }
}

impl From<bool> for Parallelism {
    /// `true` is [`Parallelism::Rayon`], `false` [`Parallelism::Serial`].
    fn from(parallel: bool) -> Self {
        if parallel { Self::Rayon } else { Self::Serial }
    }
}

impl Serialize for Parallelism {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bool(self.is_rayon())
    }
}

impl<'de> Deserialize<'de> for Parallelism {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(rename_all = "lowercase")]
        enum Name {
            Serial,
            Rayon,
        }
        #[derive(Deserialize)]
        #[serde(untagged, expecting = "true, false, \"serial\" or \"rayon\"")]
        enum Repr {
            Flag(bool),
            Name(Name),
        }
        Ok(match Repr::deserialize(d)? {
            Repr::Flag(b) => b.into(),
            Repr::Name(Name::Serial) => Self::Serial,
            Repr::Name(Name::Rayon) => Self::Rayon,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_boolean_and_the_names_and_writes_the_boolean() {
        for (json, p) in [
            ("true", Parallelism::Rayon),
            ("false", Parallelism::Serial),
            ("\"rayon\"", Parallelism::Rayon),
            ("\"serial\"", Parallelism::Serial),
        ] {
            assert_eq!(serde_json::from_str::<Parallelism>(json).unwrap(), p);
        }
        assert_eq!(serde_json::to_string(&Parallelism::Rayon).unwrap(), "true");
        assert_eq!(
            serde_json::to_string(&Parallelism::Serial).unwrap(),
            "false"
        );
        let e = serde_json::from_str::<Parallelism>("\"threads\"").unwrap_err();
        assert!(e.to_string().contains("\"serial\" or \"rayon\""), "{e}");
    }

    #[test]
    fn both_map_in_index_order() {
        let f = |i: usize| (i as f64).sqrt().sin();
        let a = Parallelism::Rayon.map_range(1000, f);
        assert_eq!(a, Parallelism::Serial.map_range(1000, f));
        assert_eq!(a[999], f(999));
        let items: Vec<u32> = (0..500).collect();
        let b = Parallelism::Rayon.map_slice(&items, |&v| v * 3);
        assert_eq!(b, Parallelism::Serial.map_slice(&items, |&v| v * 3));
        assert_eq!(b[123], 369);
    }
}
