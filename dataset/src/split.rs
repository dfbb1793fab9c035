//! Train / validation / test split by simulation seed.
//!
//! Rule: a scene goes to the split of the seed of the simulation run it was
//! cut from, `seed % 10`: 0–7 -> train, 8 -> val, 9 -> test (80/10/10 over
//! consecutive seeds). Splitting by run, not by scene, keeps near-duplicate
//! overlapping windows of one run out of two splits (no leakage); the rule
//! depends on nothing but the seed, so it is deterministic and a user can
//! pick seeds to fill a split on purpose.

/// One of the three dataset splits.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Split {
    /// Training data.
    Train,
    /// Validation data.
    Val,
    /// Held-out test data.
    Test,
}

impl Split {
    /// Every split, in folder order.
    pub const ALL: [Split; 3] = [Split::Train, Split::Val, Split::Test];

    /// The split of a simulation seed (see the module doc for the rule).
    pub fn of_seed(seed: u64) -> Split {
        match seed % 10 {
            8 => Split::Val,
            9 => Split::Test,
            _ => Split::Train,
        }
    }

    /// Folder name (`train`, `val`, `test`).
    pub fn as_str(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Val => "val",
            Split::Test => "test",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consecutive_seeds_split_80_10_10() {
        let mut counts = [0usize; 3];
        for seed in 0..1000u64 {
            counts[Split::of_seed(seed) as usize] += 1;
        }
        assert_eq!(counts, [800, 100, 100]);
        assert_eq!(Split::of_seed(18), Split::Val);
        assert_eq!(Split::of_seed(29), Split::Test);
        assert_eq!(Split::of_seed(30), Split::Train);
    }
}
