//! `--shard I/N`: a deterministic share of a sweep for one machine of a batch (a Slurm job
//! array, a CI matrix), and joining the pieces again.
//!
//! Shard I of N takes the variants whose index ≡ I − 1 (mod N). Dealing them round-robin
//! rather than in blocks keeps the shards' work even when one axis makes variants slower
//! or faster (an invalid variant costs nothing, a long mission a lot).

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::table::SweepFile;
use super::SweepError;

/// Shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` with 1 ≤ I ≤ N.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bad = |problem: &str| SweepError::Shard {
            arg: text.to_string(),
            problem: problem.to_string(),
        };
        let (i, n) = text.split_once('/').ok_or_else(|| bad("expected I/N"))?;
        let (Ok(index), Ok(count)) = (i.trim().parse::<usize>(), n.trim().parse::<usize>()) else {
            return Err(bad("expected I/N with whole numbers"));
        };
        if count == 0 || index == 0 || index > count {
            return Err(bad("needs 1 ≤ I ≤ N"));
        }
        Ok(Self { index, count })
    }

    pub fn contains(&self, variant: usize) -> bool {
        variant % self.count == self.index - 1
    }

    /// The variants of this shard out of `total`, in order.
    pub fn variants(&self, total: usize) -> Vec<usize> {
        (self.index - 1..total).step_by(self.count).collect()
    }
}

/// Joins every shard of one sweep into the file the unsharded sweep writes. Refuses pieces
/// of different sweeps, a shard missing or given twice, and a piece whose rows are not
/// exactly its shard's variants.
pub fn merge(pieces: Vec<(PathBuf, SweepFile)>) -> Result<SweepFile, SweepError> {
    let bad = |file: &PathBuf, problem: String| SweepError::Merge {
        file: file.clone(),
        problem,
    };
    let (first_file, first) = pieces
        .first()
        .ok_or_else(|| SweepError::Usage("sweep-merge needs the shards' JSON files".into()))?;
    let definition = first.sweep.clone();
    let count = first
        .shard
        .ok_or_else(|| bad(first_file, "not a shard (it has no shard I/N)".into()))?
        .count;
    let mut by_index: BTreeMap<usize, &PathBuf> = BTreeMap::new();
    let mut rows = Vec::with_capacity(definition.variants);
    for (file, piece) in &pieces {
        if piece.sweep != definition {
            return Err(bad(
                file,
                format!("belongs to a different sweep than {}", first_file.display()),
            ));
        }
        let shard = piece
            .shard
            .ok_or_else(|| bad(file, "not a shard (it has no shard I/N)".into()))?;
        if shard.count != count {
            return Err(bad(
                file,
                format!(
                    "is shard {}/{}, the others are of {count}",
                    shard.index, shard.count
                ),
            ));
        }
        if let Some(other) = by_index.insert(shard.index, file) {
            return Err(bad(
                file,
                format!("shard {}/{count} is also {}", shard.index, other.display()),
            ));
        }
        let indices: Vec<usize> = piece.rows.iter().map(|r| r.index).collect();
        if indices != shard.variants(definition.variants) {
            return Err(bad(
                file,
                format!(
                    "its rows are not the variants of shard {}/{count} (a truncated or edited file?)",
                    shard.index
                ),
            ));
        }
        rows.extend(piece.rows.iter().cloned());
    }
    if let Some(missing) = (1..=count).find(|i| !by_index.contains_key(i)) {
        return Err(SweepError::Usage(format!(
            "shard {missing}/{count} is missing"
        )));
    }
    rows.sort_by_key(|r| r.index);
    Ok(SweepFile {
        sweep: definition,
        shard: None,
        rows,
    })
}
