//! What a campaign's output folder was made from (`campaign-plan.toml`): the Holdfast version,
//! the vessel and plant files, and for each run its scenario (turned to its direction) and the
//! parameters in force, each as a 64-bit FNV-1a hash. Resuming a campaign, or adding a shard to
//! its folder, checks that it is still the same campaign: recordings of two different campaigns
//! in one folder would make one report of both.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use crate::campaign::recording_name;
use crate::runner::{parameter_text, Models};
use crate::scenario::{Scenario, Variant};
use controller::params::ControllerParams;

/// The plan file in a campaign's output folder.
pub const PLAN_FILE: &str = "campaign-plan.toml";

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    pub holdfast_version: String,
    pub vessel: String,
    pub plant: String,
    /// Recording (relative to `recordings/`) → "scenario <hash> parameters <hash>".
    pub runs: BTreeMap<String, String>,
}

/// 64-bit FNV-1a: a change detector, not a cryptographic hash.
fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn file_hash(path: &Path) -> anyhow::Result<String> {
    Ok(fnv1a(
        &std::fs::read(path).with_context(|| format!("reading {}", path.display()))?,
    ))
}

impl Plan {
    /// The plan of `variants` over `directions` of `scenario`.
    pub fn of(
        models: &Models,
        variants: &[(Variant, ControllerParams)],
        scenario: &Scenario,
        directions: &[f64],
    ) -> anyhow::Result<Self> {
        let mut runs = BTreeMap::new();
        for (v, params) in variants {
            let parameters = fnv1a(parameter_text(models, params)?.as_bytes());
            for d in directions {
                // The scenario as this run sees it; its Debug text writes every number exactly.
                let seen = fnv1a(format!("{:?}", scenario.towards(*d)).as_bytes());
                let name = Path::new(&v.folder).join(recording_name(*d));
                runs.insert(
                    name.display().to_string(),
                    format!("scenario {seen} parameters {parameters}"),
                );
            }
        }
        Ok(Self {
            holdfast_version: env!("CARGO_PKG_VERSION").into(),
            vessel: file_hash(&models.vessel_file)?,
            plant: file_hash(&models.plant_file)?,
            runs,
        })
    }

    fn path(out: &Path) -> PathBuf {
        out.join(PLAN_FILE)
    }

    /// Writes the plan into `out` (whole or not at all: a reader never sees half a plan).
    pub fn save(&self, out: &Path) -> anyhow::Result<()> {
        let path = Self::path(out);
        shared_types::files::write_atomically(&path, toml::to_string(self)?)
            .with_context(|| format!("writing {}", path.display()))
    }

    /// The plan saved in `out`, if any.
    pub fn saved(out: &Path) -> anyhow::Result<Option<Self>> {
        let path = Self::path(out);
        match std::fs::read_to_string(&path) {
            Ok(text) => Ok(Some(
                toml::from_str(&text).with_context(|| format!("reading {}", path.display()))?,
            )),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(e).with_context(|| format!("reading {}", path.display())),
        }
    }

    /// What differs between `self` (now) and `earlier`, one item each (at most a few runs
    /// named).
    fn differences(&self, earlier: &Plan) -> Vec<String> {
        let mut d = Vec::new();
        if self.holdfast_version != earlier.holdfast_version {
            d.push(format!(
                "Holdfast {} then, {} now",
                earlier.holdfast_version, self.holdfast_version
            ));
        }
        if self.vessel != earlier.vessel {
            d.push("the vessel file".into());
        }
        if self.plant != earlier.plant {
            d.push("the plant file".into());
        }
        let mut runs = Vec::new();
        for (name, now) in &self.runs {
            match earlier.runs.get(name) {
                None => runs.push(format!("{name} is new")),
                Some(then) if then != now => {
                    let what =
                        if then.split(" parameters ").next() != now.split(" parameters ").next() {
                            "scenario"
                        } else {
                            "parameters"
                        };
                    runs.push(format!("{name}: its {what}"));
                }
                _ => {}
            }
        }
        for name in earlier.runs.keys() {
            if !self.runs.contains_key(name) {
                runs.push(format!("{name} is no longer run"));
            }
        }
        let more = runs.len().saturating_sub(4);
        d.extend(runs.into_iter().take(4));
        if more > 0 {
            d.push(format!("{more} more runs"));
        }
        d
    }

    /// Checks `out` before this plan's runs go into it. A folder whose `recordings/` holds
    /// nothing yet takes this plan. One with recordings must hold this very plan: a changed
    /// campaign, or recordings without a plan, is refused with what changed.
    pub fn check_or_save(&self, out: &Path) -> anyhow::Result<()> {
        let recordings = out.join("recordings");
        let has_recordings = walk_has_recording(&recordings);
        match Self::saved(out)? {
            Some(earlier) if earlier == *self => Ok(()),
            Some(earlier) if has_recordings => bail!(
                "{} holds the recordings of another campaign than this one (changed: {}): \
                 use --replace to make them again, or another --out",
                out.display(),
                self.differences(&earlier).join("; ")
            ),
            None if has_recordings => bail!(
                "{} holds recordings but no {PLAN_FILE} saying what they were made from (an \
                 older Holdfast, or another command): use --replace to make them again, or \
                 another --out",
                out.display()
            ),
            _ => self.save(out),
        }
    }
}

/// Whether `dir` or a folder in it holds a recording.
fn walk_has_recording(dir: &Path) -> bool {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return false;
    };
    entries.flatten().any(|e| {
        let p = e.path();
        if p.is_dir() {
            walk_has_recording(&p)
        } else {
            p.extension().is_some_and(|x| x == "mcap")
        }
    })
}
