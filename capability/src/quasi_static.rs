//! Levels 1 and 2: the static balance of 1.25 × (wind + current + wave drift) against the
//! thrusters, per direction and Beaufort row, for the intact vessel and each redundancy group
//! lost. Level 1 takes the standard's prescriptive loads and nominal thrust; Level 2 the
//! project's own load models (Blendermann wind, the plant's current model, the BEM mean drift
//! in a Pierson-Moskowitz sea) and the vessel file's thrust ratings, with the same losses.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use controller::allocation::Actuation;
use plant_sim::config::PlantConfig;
use plant_sim::environment::EnvironmentConfig;
use plant_sim::mean_loads::MeanLoadModel;
use serde::Serialize;
use shared_types::config::VesselConfig;
use vessel_model::HydroDatabase;

use crate::balance::{balance, ThrustLimits};
use crate::beaufort::{SeaState, HIGHEST_NUMBER};
use crate::error::CapabilityError;
use crate::level1_loads::{prescriptive_loads, DnvLoads, Level1Hull};
use crate::numbers::{capability_number, combined_wcsf, Notation};
use crate::thrust::{interaction_sectors, loss_factors, ratings, Rating, ThrustRating};

/// The standard's factor on the environmental loads [3.1.2.2].
pub const LOAD_FACTOR: f64 = 1.25;
/// Bisection steps for the limiting wind speed between two rows (≈ 0.05 m/s).
const WIND_BISECTIONS: usize = 6;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Level {
    One,
    Two,
}

impl Level {
    pub fn number(&self) -> u8 {
        match self {
            Level::One => 1,
            Level::Two => 2,
        }
    }
}

/// The environment's loads on the hull, body frame, unfactored.
pub enum LoadModel<'a> {
    Prescriptive(Level1Hull),
    Project(MeanLoadModel<'a>),
}

impl LoadModel<'_> {
    /// [X, Y, N] (SI, body frame) of `sea` coming from `beta_rad` (clockwise from the bow) on
    /// the vessel at heading 0.
    pub fn loads(&self, sea: &SeaState, beta_rad: f64) -> [f64; 3] {
        match self {
            LoadModel::Prescriptive(h) => {
                DnvLoads::to_body(prescriptive_loads(h, sea, beta_rad).total())
            }
            LoadModel::Project(m) => m
                .loads(&collinear_environment(sea, beta_rad, 0, false), 0.0)
                .total(),
        }
    }
}

/// `sea` from `beta_rad` (relative to the bow of a vessel heading north) as a plant
/// environment: everything going towards β + 180°, PM waves (JONSWAP γ = 1), long-crested.
/// `seed` seeds the waves and the NPD gusts (`gusts`) of a time-domain run.
pub fn collinear_environment(
    sea: &SeaState,
    beta_rad: f64,
    seed: u64,
    gusts: bool,
) -> EnvironmentConfig {
    let from_deg = beta_rad.to_degrees();
    let step = crate::window::ForecastStep {
        time_h: 0.0,
        hs_m: sea.hs_m,
        tp_s: sea.tp_s,
        wave_from_deg: from_deg,
        wind_m_s: sea.wind_m_s,
        wind_from_deg: from_deg,
        current_m_s: sea.current_m_s,
        current_towards_deg: (from_deg + 180.0).rem_euclid(360.0),
    };
    crate::window::environment(&step, seed, 1.0, gusts)
}

/// One failure case: the intact vessel (nothing lost) or a redundancy group lost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    pub name: String,
    /// Thruster indices (from 0).
    pub lost: Vec<usize>,
}

impl Case {
    /// Intact first, then each redundancy group of the vessel.
    pub fn all(vessel: &VesselConfig) -> Vec<Case> {
        std::iter::once(Case {
            name: "intact".into(),
            lost: Vec::new(),
        })
        .chain(vessel.redundancy_groups.iter().map(|g| Case {
            name: g.name.clone(),
            lost: g.thrusters.clone(),
        }))
        .collect()
    }

    fn lost_flags(&self, n: usize) -> Vec<bool> {
        (0..n).map(|i| self.lost.contains(&i)).collect()
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct DirectionResult {
    /// Where the environment comes from, clockwise from the bow (deg).
    pub direction_deg: f64,
    pub number: u8,
    /// The wind speed (m/s) up to which the balance holds, the other quantities interpolated
    /// between the rows; the row's wind for number 11 (the table ends there).
    pub limiting_wind_m_s: f64,
    /// At the number's row: each thruster's thrust before losses as a share of its maximum
    /// nominal thrust (None: lost), and the total Σ|T| / ΣT_max.
    pub utilisation: Vec<Option<f64>>,
    pub total_utilisation: f64,
    /// The factored load at the first row that failed (kN, kN, kN·m), if one did.
    pub failing_load_kn: Option<[f64; 3]>,
}

#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    pub case: Case,
    pub directions: Vec<DirectionResult>,
}

impl QuasiStaticResult {
    pub fn level_number(&self) -> u8 {
        self.level.number()
    }

    /// Per direction, the lowest limiting wind speed over the groups (the intact one without
    /// groups).
    pub fn wcsf_wind(&self) -> Vec<f64> {
        (0..self.directions_deg.len())
            .map(|k| {
                let groups = if self.cases.len() > 1 {
                    &self.cases[1..]
                } else {
                    &self.cases[..]
                };
                groups
                    .iter()
                    .map(|c| c.directions[k].limiting_wind_m_s)
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }
}

impl CaseResult {
    pub fn numbers(&self) -> Vec<u8> {
        self.directions.iter().map(|d| d.number).collect()
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct QuasiStaticResult {
    pub level: Level,
    pub vessel: String,
    pub load_factor: f64,
    pub directions_deg: Vec<f64>,
    /// Intact first, then each group.
    pub cases: Vec<CaseResult>,
    /// Per direction, the lowest number over the groups (None without groups).
    pub wcsf: Option<Vec<u8>>,
    pub notation: Notation,
    pub thruster_names: Vec<String>,
    /// Maximum nominal thrust ahead per thruster (N).
    pub ratings_n: Vec<f64>,
}

/// Everything a quasi-static analysis reads.
pub struct QuasiStaticInputs<'a> {
    pub vessel: &'a VesselConfig,
    pub plant: &'a PlantConfig,
    pub db: &'a HydroDatabase,
    pub level: Level,
    pub step_deg: f64,
    pub threads: usize,
}

pub(crate) struct Analysis<'a> {
    pub(crate) vessel: &'a VesselConfig,
    pub(crate) loads: LoadModel<'a>,
    pub(crate) ratings: Vec<ThrustRating>,
}

impl<'a> Analysis<'a> {
    /// Level 2: the project's load models and the vessel file's ratings.
    pub(crate) fn level2(inp: &QuasiStaticInputs<'a>) -> Result<Self, CapabilityError> {
        Ok(Analysis {
            vessel: inp.vessel,
            loads: LoadModel::Project(MeanLoadModel::new(inp.vessel, inp.plant, inp.db)),
            ratings: ratings(inp.vessel, Rating::VesselFile)?,
        })
    }

    pub(crate) fn limits(
        &self,
        case: &Case,
        sea: &SeaState,
        beta: f64,
    ) -> Result<(ThrustLimits, Vec<f64>), CapabilityError> {
        let n = self.vessel.thrusters.len();
        let lost = case.lost_flags(n);
        let beta_t = loss_factors(self.vessel, sea, beta)?;
        let limits = ThrustLimits {
            ahead_n: (0..n)
                .map(|i| {
                    if lost[i] {
                        0.0
                    } else {
                        self.ratings[i].ahead_n * beta_t[i]
                    }
                })
                .collect(),
            astern_n: (0..n)
                .map(|i| {
                    if lost[i] {
                        0.0
                    } else {
                        self.ratings[i].astern_n * beta_t[i]
                    }
                })
                .collect(),
            sectors: interaction_sectors(self.vessel, &lost)?,
            lost,
        };
        Ok((limits, beta_t))
    }

    /// Does the balance hold in `sea`? With the actuation that holds it.
    fn holds(
        &self,
        case: &Case,
        sea: &SeaState,
        beta: f64,
        warm: Option<&Actuation>,
    ) -> Result<(bool, Actuation, [f64; 3], Vec<f64>), CapabilityError> {
        let load = self.loads.loads(sea, beta);
        let demand = load.map(|v| -LOAD_FACTOR * v);
        let (limits, beta_t) = self.limits(case, sea, beta)?;
        let b = balance(self.vessel, &limits, demand, warm)?;
        Ok((b.holds, b.actuation, demand, beta_t))
    }

    /// The balance of `demand` with the thrust losses of `sea` from `beta`.
    pub(crate) fn balance_demand(
        &self,
        case: &Case,
        sea: &SeaState,
        beta: f64,
        demand: [f64; 3],
        warm: Option<&Actuation>,
    ) -> Result<crate::balance::Balance, CapabilityError> {
        let (limits, _) = self.limits(case, sea, beta)?;
        balance(self.vessel, &limits, demand, warm)
    }

    fn direction(
        &self,
        case: &Case,
        direction_deg: f64,
    ) -> Result<DirectionResult, CapabilityError> {
        let beta = direction_deg.to_radians();
        let mut warm: Option<Actuation> = None;
        let mut at_number: Option<(Actuation, Vec<f64>)> = None;
        let mut rows = Vec::new();
        let mut failing_load_kn = None;
        for number in 1..=HIGHEST_NUMBER {
            let (ok, a, demand, beta_t) =
                self.holds(case, &SeaState::of_number(number), beta, warm.as_ref())?;
            rows.push(ok);
            if !ok {
                failing_load_kn = Some(demand.map(|v| v / 1e3));
                break;
            }
            warm = Some(a);
            at_number = Some((a, beta_t));
        }
        let number = capability_number(rows);
        let limiting_wind_m_s = if number == HIGHEST_NUMBER {
            SeaState::of_number(number).wind_m_s
        } else {
            let (mut lo, mut hi) = (
                SeaState::of_number(number).wind_m_s,
                SeaState::of_number(number + 1).wind_m_s,
            );
            for _ in 0..WIND_BISECTIONS {
                let mid = 0.5 * (lo + hi);
                let (ok, a, _, _) =
                    self.holds(case, &SeaState::at_wind_speed(mid), beta, warm.as_ref())?;
                if ok {
                    lo = mid;
                    warm = Some(a);
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let n = self.vessel.thrusters.len();
        let (utilisation, total_utilisation) = match &at_number {
            Some((a, beta_t)) => {
                let u: Vec<Option<f64>> = (0..n)
                    .map(|i| {
                        (!case.lost.contains(&i))
                            .then(|| a.thrust_n[i].abs() / beta_t[i] / self.ratings[i].ahead_n)
                    })
                    .collect();
                let used: f64 = (0..n)
                    .filter(|i| !case.lost.contains(i))
                    .map(|i| a.thrust_n[i].abs() / beta_t[i])
                    .sum();
                let max: f64 = (0..n)
                    .filter(|i| !case.lost.contains(i))
                    .map(|i| self.ratings[i].ahead_n)
                    .sum();
                (u, used / max.max(1.0))
            }
            None => (vec![None; n], 0.0),
        };
        Ok(DirectionResult {
            direction_deg,
            number,
            limiting_wind_m_s,
            utilisation,
            total_utilisation,
            failing_load_kn,
        })
    }
}

/// The directions of a polar at `step_deg` (0 to 360, exclusive).
pub fn directions(step_deg: f64) -> Vec<f64> {
    let n = (360.0 / step_deg).round().max(1.0) as usize;
    (0..n).map(|k| k as f64 * 360.0 / n as f64).collect()
}

/// Runs `work` for every task index on `threads` threads, results in task order.
pub(crate) fn parallel<T: Send>(
    tasks: usize,
    threads: usize,
    work: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    let results: Mutex<Vec<Option<T>>> = Mutex::new((0..tasks).map(|_| None).collect());
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..threads.clamp(1, tasks.max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= tasks {
                    break;
                }
                let r = work(k);
                results.lock().expect("results")[k] = Some(r);
            });
        }
    });
    results
        .into_inner()
        .expect("results")
        .into_iter()
        .map(|r| r.expect("every task ran"))
        .collect()
}

/// Runs the analysis over every case and direction on `threads` threads. Deterministic:
/// each (case, direction) runs its rows in order, whatever the thread it lands on.
pub fn run(inp: &QuasiStaticInputs<'_>) -> Result<QuasiStaticResult, CapabilityError> {
    if !(inp.step_deg > 0.0 && inp.step_deg <= 10.0) {
        return Err(CapabilityError::Input(format!(
            "direction step {} deg: the standard asks for 10° or finer (0 < step ≤ 10)",
            inp.step_deg
        )));
    }
    let (loads, rating) = match inp.level {
        Level::One => (
            LoadModel::Prescriptive(Level1Hull::from_vessel(inp.vessel, &inp.plant.wind)?),
            Rating::Nominal,
        ),
        Level::Two => (
            LoadModel::Project(MeanLoadModel::new(inp.vessel, inp.plant, inp.db)),
            Rating::VesselFile,
        ),
    };
    let analysis = Analysis {
        vessel: inp.vessel,
        loads,
        ratings: ratings(inp.vessel, rating)?,
    };
    let cases = Case::all(inp.vessel);
    let dirs = directions(inp.step_deg);
    let nd = dirs.len();
    let mut results = parallel(cases.len() * nd, inp.threads, |k| {
        analysis.direction(&cases[k / nd], dirs[k % nd])
    })
    .into_iter();
    let mut case_results = Vec::with_capacity(cases.len());
    for case in cases {
        let directions = results.by_ref().take(nd).collect::<Result<Vec<_>, _>>()?;
        case_results.push(CaseResult { case, directions });
    }
    let groups: Vec<Vec<u8>> = case_results[1..].iter().map(|c| c.numbers()).collect();
    let wcsf = combined_wcsf(&groups);
    let notation = Notation::new(
        inp.level.number(),
        &dirs,
        &case_results[0].numbers(),
        wcsf.as_deref(),
    );
    Ok(QuasiStaticResult {
        level: inp.level,
        vessel: inp.vessel.name.clone(),
        load_factor: LOAD_FACTOR,
        directions_deg: dirs,
        cases: case_results,
        wcsf,
        notation,
        thruster_names: inp
            .vessel
            .thrusters
            .iter()
            .map(|t| t.name.clone())
            .collect(),
        ratings_n: analysis.ratings.iter().map(|r| r.ahead_n).collect(),
    })
}

/// One redundancy group's consequence in one direction of the consequence environment.
#[derive(Debug, Clone, Serialize)]
pub struct Consequence {
    pub direction_deg: f64,
    pub holds: bool,
    /// What the thrusters leave unbalanced (kN, kN, kN·m), factored.
    pub residual_kn: [f64; 3],
    /// Distance (m) and heading change (deg) the residual gives from rest in `drift_off_s`,
    /// against the low-frequency inertia (damping neglected: an upper bound).
    pub drift_off_m: f64,
    pub heading_drift_deg: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ConsequenceReport {
    pub environment: String,
    pub load_factor: f64,
    pub drift_off_s: f64,
    pub directions_deg: Vec<f64>,
    /// Intact first, then each group.
    pub cases: Vec<(Case, Vec<Consequence>)>,
}

impl ConsequenceReport {
    /// Per direction, the groups whose loss alone loses the position the intact vessel holds.
    pub fn single_points_of_failure(&self) -> Vec<(f64, Vec<String>)> {
        let intact = &self.cases[0].1;
        self.directions_deg
            .iter()
            .enumerate()
            .map(|(k, d)| {
                let names = self.cases[1..]
                    .iter()
                    .filter(|(_, r)| intact[k].holds && !r[k].holds)
                    .map(|(c, _)| c.name.clone())
                    .collect();
                (*d, names)
            })
            .collect()
    }
}

/// Consequence analysis: `environment` (turned to come from each direction; its waves also
/// set the thrust losses) against the intact vessel and each group lost, with the project's
/// load models and the vessel file's ratings (as Level 2).
pub fn consequences(
    inp: &QuasiStaticInputs<'_>,
    environment: &EnvironmentConfig,
    environment_name: &str,
    load_factor: f64,
    drift_off_s: f64,
) -> Result<ConsequenceReport, CapabilityError> {
    let analysis = Analysis::level2(inp)?;
    let LoadModel::Project(model) = &analysis.loads else {
        unreachable!("built above")
    };
    let sea = SeaState {
        wind_m_s: environment
            .wind
            .as_ref()
            .map(|w| w.speed_m_s)
            .unwrap_or(0.0),
        hs_m: environment.waves.as_ref().map(|w| w.hs_m).unwrap_or(0.0),
        tp_s: environment.waves.as_ref().map(|w| w.tp_s).unwrap_or(1.0),
        current_m_s: environment
            .current
            .as_ref()
            .map(|c| c.speed_m_s)
            .unwrap_or(0.0),
    };
    let inertia = vessel_model::low_frequency_inertia(inp.vessel, inp.db);
    let cases = Case::all(inp.vessel);
    let dirs = directions(inp.step_deg);
    let nd = dirs.len();
    let mut results = parallel(cases.len() * nd, inp.threads, |k| {
        let (case, d) = (&cases[k / nd], dirs[k % nd]);
        let beta = d.to_radians();
        let mut env = environment.clone();
        let towards = (d + 180.0).rem_euclid(360.0);
        if let Some(w) = &mut env.waves {
            w.direction_deg = towards;
        }
        if let Some(w) = &mut env.wind {
            w.direction_deg = towards;
            w.gust = None;
        }
        if let Some(c) = &mut env.current {
            c.direction_deg = towards;
        }
        env.thruster_faults.clear();
        let demand = model.loads(&env, 0.0).total().map(|v| -load_factor * v);
        let b = analysis.balance_demand(case, &sea, beta, demand, None)?;
        let r = b.residual;
        let a = (r[0] / inertia[0]).hypot(r[1] / inertia[1]);
        Ok(Consequence {
            direction_deg: d,
            holds: b.holds,
            residual_kn: r.map(|v| v / 1e3),
            drift_off_m: if b.holds {
                0.0
            } else {
                0.5 * a * drift_off_s * drift_off_s
            },
            heading_drift_deg: if b.holds {
                0.0
            } else {
                (0.5 * r[2].abs() / inertia[2] * drift_off_s * drift_off_s).to_degrees()
            },
        })
    })
    .into_iter();
    let mut out = Vec::with_capacity(cases.len());
    for case in cases {
        let rows = results
            .by_ref()
            .take(nd)
            .collect::<Result<Vec<_>, CapabilityError>>()?;
        out.push((case, rows));
    }
    Ok(ConsequenceReport {
        environment: environment_name.to_string(),
        load_factor,
        drift_off_s,
        directions_deg: dirs,
        cases: out,
    })
}
