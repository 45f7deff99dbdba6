//! What a run, or a sweep's case, came to: the one verdict that every
//! output reads.

use serde::{Deserialize, Serialize};

/// What a run, or a sweep's case, came to. Its name ([`Verdict::name`],
/// `Display`, serde) is the stable one of the text, JSON, JUnit and MCAP
/// outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum Verdict {
    /// Every check that decides the verdict holds.
    Pass,
    /// A check failed.
    Fail,
    /// Exactly the world's `expected_failures` failed.
    ExpectedFail,
    /// The world expects failures and none came.
    UnexpectedPass,
    /// Stopped from outside before it could be judged.
    Interrupted,
    /// The run could not finish: an error, not a verdict on the supervisor.
    Error,
}

impl Verdict {
    /// Every verdict, in the order of the declaration.
    pub const ALL: [Verdict; 6] = [
        Verdict::Pass,
        Verdict::Fail,
        Verdict::ExpectedFail,
        Verdict::UnexpectedPass,
        Verdict::Interrupted,
        Verdict::Error,
    ];

    /// The names, comma-separated.
    fn names() -> String {
        Verdict::ALL.map(Verdict::name).join(", ")
    }

    /// The stable name, e.g. `EXPECTED_FAIL`.
    pub const fn name(self) -> &'static str {
        match self {
            Verdict::Pass => "PASS",
            Verdict::Fail => "FAIL",
            Verdict::ExpectedFail => "EXPECTED_FAIL",
            Verdict::UnexpectedPass => "UNEXPECTED_PASS",
            Verdict::Interrupted => "INTERRUPTED",
            Verdict::Error => "ERROR",
        }
    }
}

impl Verdict {
    /// Whether the run did what its world expects: [`Verdict::Pass`], or
    /// [`Verdict::ExpectedFail`]. The exit code and a sweep's count of
    /// runs "as expected" follow it.
    pub const fn as_expected(self) -> bool {
        matches!(self, Verdict::Pass | Verdict::ExpectedFail)
    }
}

impl std::str::FromStr for Verdict {
    type Err = String;

    /// The verdict of that stable name, e.g. `EXPECTED_FAIL`.
    fn from_str(name: &str) -> Result<Verdict, String> {
        Verdict::ALL
            .into_iter()
            .find(|v| v.name() == name)
            .ok_or_else(|| format!("is not a verdict; expected one of {}", Verdict::names()))
    }
}

impl std::fmt::Display for Verdict {
    /// The name, padded to the formatter's width.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}
