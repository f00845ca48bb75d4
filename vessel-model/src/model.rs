//! The vessel as a DP controller models it, read from the plant file without the plant: only
//! its `[hydrodynamics]` and `[wind]` tables, with the same types and range checks as the
//! plant's own reading of the file (the plant simulator validates the whole file; the other
//! tables are not this crate's business).

use std::path::{Path, PathBuf};

use serde::Deserialize;
use shared_types::config::{load_toml, ConfigError, VesselConfig};

use crate::hydro::{HydroDatabase, HydroFileError, HydroSource};
use crate::inertia::low_frequency_inertia;
use crate::wind::WindModel;

/// What a controller needs of its vessel: the low-frequency inertia of its estimator and
/// motion control, and the wind coefficients of its wind feed-forward.
#[derive(Debug, Clone, PartialEq)]
pub struct VesselModel {
    /// diag(M_RB + A(0)) in surge, sway and yaw (kg, kg, kg·m²): [`low_frequency_inertia`] of
    /// the vessel's mass properties and the BEM database of the plant file.
    pub inertia: [f64; 3],
    /// The Blendermann coefficients of the plant file's `[wind]`.
    pub wind: WindModel,
}

/// Why a plant file gives no [`VesselModel`].
#[derive(Debug, thiserror::Error)]
pub enum VesselModelError {
    /// The plant file, or a key of its `[hydrodynamics]` or `[wind]` table.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The BEM database that `hydrodynamics.wamit` names (the source says which data file and
    /// line).
    #[error("{}: hydrodynamics.wamit: hydrodynamic database", plant_file.display())]
    Data {
        plant_file: PathBuf,
        #[source]
        source: HydroFileError,
    },
}

/// The two tables of the plant file this crate reads; the others are left to the plant.
#[derive(Deserialize)]
struct VesselTables {
    hydrodynamics: HydroSource,
    wind: WindModel,
}

impl VesselModel {
    /// Reads `[hydrodynamics]` and `[wind]` of `plant_file` (strictly: unknown keys in them are
    /// refused, ranges checked) and the BEM database, whose path is relative to the plant
    /// file's folder.
    pub fn load(vessel: &VesselConfig, plant_file: &Path) -> Result<Self, VesselModelError> {
        let tables: VesselTables = load_toml(plant_file)?;
        tables.hydrodynamics.validate(plant_file)?;
        tables.wind.validate(plant_file)?;
        let base = plant_file.parent().unwrap_or(Path::new("."));
        let db =
            HydroDatabase::load(&tables.hydrodynamics, base, &vessel.mass).map_err(|source| {
                VesselModelError::Data {
                    plant_file: plant_file.to_path_buf(),
                    source,
                }
            })?;
        Ok(Self {
            inertia: low_frequency_inertia(vessel, &db),
            wind: tables.wind,
        })
    }
}

/// The range check of a plant-file key: `v` finite and within lo ..= hi, else an error naming
/// `file` and `key` (one copy for this crate's tables and the plant's).
pub fn check_within(file: &Path, key: &str, v: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(
            file,
            key,
            format!("must be within [{lo}, {hi}], got {v}"),
        ))
    }
}

impl HydroSource {
    /// The range checks of the plant file's `[hydrodynamics]` (`file` for messages).
    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        check_within(
            file,
            "hydrodynamics.rho_kg_m3",
            self.rho_kg_m3,
            900.0,
            1100.0,
        )?;
        check_within(file, "hydrodynamics.g_m_s2", self.g_m_s2, 9.7, 9.9)?;
        check_within(
            file,
            "hydrodynamics.length_scale_m",
            self.length_scale_m,
            1e-3,
            1e3,
        )?;
        if let Some(w) = self.omega_max_rad_s {
            check_within(file, "hydrodynamics.omega_max_rad_s", w, 1e-3, 1e3)?;
        }
        Ok(())
    }
}

impl WindModel {
    /// The range checks of the plant file's `[wind]` (`file` for messages).
    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        check_within(
            file,
            "wind.frontal_area_m2",
            self.frontal_area_m2,
            1e-3,
            1e6,
        )?;
        check_within(
            file,
            "wind.lateral_area_m2",
            self.lateral_area_m2,
            1e-3,
            1e6,
        )?;
        check_within(
            file,
            "wind.length_overall_m",
            self.length_overall_m,
            1e-3,
            1e4,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repo(rel: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
    }

    fn vessel() -> VesselConfig {
        VesselConfig::load(&repo("config/vessels/shuttle_tanker.toml")).unwrap()
    }

    /// The bundled plant file with `old` replaced by `new`, written to a fresh folder (the
    /// data path made absolute so it still resolves).
    fn edited(name: &str, old: &str, new: &str) -> PathBuf {
        let plant = repo("config/plant/shuttle_tanker.toml");
        let text = std::fs::read_to_string(&plant).unwrap();
        assert!(text.contains(old), "{old}");
        let data = plant
            .parent()
            .unwrap()
            .join("../../data/hydro/shuttle_tanker/tanker");
        let text = text
            .replace(
                "\"../../data/hydro/shuttle_tanker/tanker\"",
                &format!("{:?}", data.display().to_string()),
            )
            .replace(old, new);
        let dir = std::env::temp_dir().join(format!("hf_vessel_model_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join(format!("{name}.toml"));
        std::fs::write(&f, text).unwrap();
        f
    }

    #[test]
    fn the_bundled_plant_file_gives_the_databases_low_frequency_inertia_and_its_wind() {
        let v = vessel();
        let plant = repo("config/plant/shuttle_tanker.toml");
        let m = VesselModel::load(&v, &plant).unwrap();
        let tables: VesselTables = load_toml(&plant).unwrap();
        let db =
            HydroDatabase::load(&tables.hydrodynamics, plant.parent().unwrap(), &v.mass).unwrap();
        assert_eq!(
            m.inertia.map(f64::to_bits),
            low_frequency_inertia(&v, &db).map(f64::to_bits)
        );
        assert!(m.inertia.iter().all(|x| x.is_finite() && *x > 0.0));
        assert_eq!(m.wind, tables.wind);
        assert_eq!(m.wind.frontal_area_m2, 320.0);
    }

    #[test]
    fn other_tables_are_not_read_but_these_two_are_strict_and_range_checked() {
        let v = vessel();
        // A key the plant would refuse, outside the two tables: not this crate's business.
        let f = edited(
            "other",
            "cross_flow_drag = 0.76",
            "cross_flow_drag = 0.76\nfoo = 1",
        );
        assert!(VesselModel::load(&v, &f).is_ok());
        // An unknown key in [wind] is refused, naming it.
        let f = edited(
            "unknown",
            "length_overall_m = 137.0",
            "length_overall_m = 137.0\nlength_m = 1.0",
        );
        let e = VesselModel::load(&v, &f).unwrap_err();
        assert!(
            matches!(&e, VesselModelError::Config(c) if c.file == f && c.reason.contains("length_m")),
            "{e}"
        );
        // A value out of range names the file and the key.
        let f = edited("range", "rho_kg_m3 = 1025.0", "rho_kg_m3 = 10.0");
        let e = VesselModel::load(&v, &f).unwrap_err();
        assert!(
            matches!(&e, VesselModelError::Config(c) if c.key == "hydrodynamics.rho_kg_m3" && c.reason.contains("[900, 1100]")),
            "{e}"
        );
        let f = edited(
            "wind_range",
            "frontal_area_m2 = 320.0",
            "frontal_area_m2 = -1.0",
        );
        let e = VesselModel::load(&v, &f).unwrap_err();
        assert!(
            matches!(&e, VesselModelError::Config(c) if c.key == "wind.frontal_area_m2"),
            "{e}"
        );
        // A missing table is named.
        let f = edited("no_wind", "[wind]", "[wind_coefficients]");
        let e = VesselModel::load(&v, &f).unwrap_err();
        assert!(
            matches!(&e, VesselModelError::Config(c) if c.key == "wind"),
            "{e}"
        );
    }

    #[test]
    fn the_data_path_is_relative_to_the_plant_files_folder_and_a_missing_database_is_named() {
        let v = vessel();
        // The bundled file's relative path does not resolve from the temporary folder.
        let plant = repo("config/plant/shuttle_tanker.toml");
        let text = std::fs::read_to_string(&plant).unwrap();
        let dir = std::env::temp_dir().join(format!("hf_vessel_model_rel_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("plant.toml");
        std::fs::write(&f, text).unwrap();
        let e = VesselModel::load(&v, &f).unwrap_err();
        let VesselModelError::Data { plant_file, source } = &e else {
            panic!("{e}")
        };
        assert_eq!(plant_file, &f);
        assert!(
            source.file.ends_with("data/hydro/shuttle_tanker/tanker.1"),
            "{source}"
        );
        assert!(
            e.to_string().contains("plant.toml: hydrodynamics.wamit"),
            "{e}"
        );
    }
}
