//! The three dataset formats, by name.

/// A dataset file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// Argoverse 2 motion forecasting (parquet + map JSON per scenario).
    Av2,
    /// Argoverse 1 forecasting CSV.
    Av1,
    /// trafficloop native shards (lossless, fast).
    Native,
}

impl Format {
    /// Parses `av2`, `av1` or `native`.
    pub fn parse(s: &str) -> Option<Format> {
        match s {
            "av2" => Some(Format::Av2),
            "av1" => Some(Format::Av1),
            "native" => Some(Format::Native),
            _ => None,
        }
    }

    /// Name used on the command line and in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Format::Av2 => "av2",
            Format::Av1 => "av1",
            Format::Native => "native",
        }
    }
}
