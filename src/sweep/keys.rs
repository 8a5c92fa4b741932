//! `--set KEY=FROM:TO:N`: one axis of a sweep, what its key names (a URDF dimension or mass,
//! or a scenario value by its TOML path), and the cartesian product of the axes.

use serde::{Deserialize, Serialize};

use super::SweepError;

/// A dimension of Table 2, as derived from the URDF joint origins (metres).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmDimension {
    A1,
    A2,
    A3,
    A4,
    A5,
    D1,
    Y5p,
}

/// What a key changes in the URDF.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum UrdfKey {
    Arm(ArmDimension),
    /// `chassis.track_gauge`: distance between the track centre lines (m).
    TrackGauge,
    /// `mass.LINK`: the link's mass (kg).
    Mass(String),
}

/// What a key changes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    Urdf(UrdfKey),
    /// A scenario value by its dotted TOML path.
    Scenario(Vec<String>),
}

impl Target {
    pub fn of_key(key: &str) -> Result<Self, String> {
        let arm = |d| Ok(Target::Urdf(UrdfKey::Arm(d)));
        match key {
            "arm.a1" => arm(ArmDimension::A1),
            "arm.a2" => arm(ArmDimension::A2),
            "arm.a3" => arm(ArmDimension::A3),
            "arm.a4" => arm(ArmDimension::A4),
            "arm.a5" => arm(ArmDimension::A5),
            "arm.d1" => arm(ArmDimension::D1),
            "arm.y5p" => arm(ArmDimension::Y5p),
            "chassis.track_gauge" => Ok(Target::Urdf(UrdfKey::TrackGauge)),
            // The variant scenario must point at the variant URDF.
            "robot.urdf" => Err("robot.urdf is set by the sweep itself".into()),
            _ => {
                if let Some(link) = key.strip_prefix("mass.") {
                    if link.is_empty() {
                        return Err("mass.LINK needs a link name".into());
                    }
                    return Ok(Target::Urdf(UrdfKey::Mass(link.to_string())));
                }
                let path: Vec<String> = key.split('.').map(str::to_string).collect();
                if path.iter().any(|p| p.is_empty() || p.trim() != p) {
                    return Err(format!("'{key}' is not a dotted TOML path"));
                }
                Ok(Target::Scenario(path))
            }
        }
    }
}

/// One `--set`: N values from FROM to TO, both included, evenly spaced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub key: String,
    pub from: f64,
    pub to: f64,
    pub n: usize,
}

impl Axis {
    /// Parses `KEY=FROM:TO:N`. FROM > TO sweeps downwards; N = 1 needs FROM = TO.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bad = |problem: String| SweepError::Set {
            arg: text.to_string(),
            problem,
        };
        let (key, range) = text
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=FROM:TO:N".into()))?;
        let key = key.trim();
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        let [from, to, n] = parts[..] else {
            return Err(bad(format!(
                "expected FROM:TO:N after '=', found '{range}'"
            )));
        };
        let number = |s: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("'{s}' is not a finite number")))
        };
        let (from, to) = (number(from)?, number(to)?);
        let n: usize = n
            .parse()
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| bad(format!("N must be a whole number ≥ 1, found '{n}'")))?;
        if n == 1 && from != to {
            return Err(bad(
                "N = 1 takes one value: FROM and TO must be equal".into()
            ));
        }
        Target::of_key(key).map_err(bad)?;
        Ok(Self {
            key: key.to_string(),
            from,
            to,
            n,
        })
    }

    pub fn target(&self) -> Target {
        Target::of_key(&self.key).expect("checked when parsed")
    }

    /// The k-th value. Rounded to 12 significant digits so that 1.3:1.9:5 gives 1.45, not
    /// 1.4500000000000002 — far below any tolerance a design has.
    pub fn value(&self, k: usize) -> f64 {
        if self.n == 1 {
            return self.from;
        }
        let t = k as f64 / (self.n - 1) as f64;
        let v = self.from * (1.0 - t) + self.to * t;
        format!("{v:.11e}").parse().expect("a formatted f64 parses")
    }

    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|k| self.value(k)).collect()
    }
}

/// The cartesian product of the axes. Variant i counts like nested loops in `--set` order:
/// the first axis varies slowest, the last fastest.
#[derive(Debug, Clone)]
pub struct Grid {
    pub axes: Vec<Axis>,
    count: usize,
}

impl Grid {
    pub fn new(axes: Vec<Axis>) -> Result<Self, SweepError> {
        if axes.is_empty() {
            return Err(SweepError::Usage("a sweep needs at least one --set".into()));
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.key == a.key) {
                return Err(SweepError::Usage(format!("--set {} is given twice", a.key)));
            }
        }
        let count = axes
            .iter()
            .try_fold(1usize, |acc, a| acc.checked_mul(a.n))
            .ok_or_else(|| SweepError::Usage("the sweep has too many variants".into()))?;
        Ok(Self { axes, count })
    }

    pub fn count(&self) -> usize {
        self.count
    }

    /// The value of every axis in variant `index`.
    pub fn values_at(&self, index: usize) -> Vec<f64> {
        assert!(index < self.count, "variant {index} of {}", self.count);
        let mut rest = index;
        let mut values = vec![0.0; self.axes.len()];
        for (slot, axis) in values.iter_mut().zip(&self.axes).rev() {
            *slot = axis.value(rest % axis.n);
            rest /= axis.n;
        }
        values
    }
}
