//! The plant file (`config/plant/*.toml`): where the hydrodynamic data is and the models that
//! complete it (radiation cutoff, added damping, wind and current coefficients).

use std::path::{Path, PathBuf};

use serde::Deserialize;
use shared_types::config::{load_toml, ConfigError};
use vessel_model::{check_within, HydroSource, WindModel};

use crate::cummins::{DampingConfig, RadiationConfig};
use crate::environment::current::CurrentModel;

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantConfig {
    pub hydrodynamics: HydroSource,
    pub radiation: RadiationConfig,
    pub damping: DampingConfig,
    pub wind: WindModel,
    pub current: CurrentModel,
    #[serde(skip)]
    pub source: PathBuf,
}

impl PlantConfig {
    pub fn load(file: &Path) -> Result<Self, ConfigError> {
        let mut c: Self = load_toml(file)?;
        c.source = file.to_path_buf();
        let check = |key: &str, v: f64, lo: f64, hi: f64| check_within(file, key, v, lo, hi);
        c.hydrodynamics.validate(file)?;
        check("radiation.cutoff_s", c.radiation.cutoff_s, 5.0, 300.0)?;
        check(
            "radiation.taper_fraction",
            c.radiation.taper_fraction,
            0.0,
            1.0,
        )?;
        check(
            "damping.roll_viscous_fraction",
            c.damping.roll_viscous_fraction,
            0.0,
            0.5,
        )?;
        for (i, t) in c.damping.low_frequency_time_constants_s.iter().enumerate() {
            check(
                &format!("damping.low_frequency_time_constants_s[{i}]"),
                *t,
                1.0,
                1e6,
            )?;
        }
        c.wind.validate(file)?;
        check("current.length_m", c.current.length_m, 1e-3, 1e4)?;
        check("current.draught_m", c.current.draught_m, 1e-3, 1e3)?;
        check(
            "current.wetted_surface_m2",
            c.current.wetted_surface_m2,
            1e-3,
            1e7,
        )?;
        check(
            "current.cross_flow_drag",
            c.current.cross_flow_drag,
            0.0,
            5.0,
        )?;
        Ok(c)
    }

    /// Directory the data path is relative to.
    pub fn base(&self) -> &Path {
        self.source.parent().unwrap_or(Path::new("."))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_time_constant_vector_of_the_wrong_length_is_refused() {
        let base =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/plant/shuttle_tanker.toml");
        let text = std::fs::read_to_string(&base).unwrap();
        let old = "low_frequency_time_constants_s = [2000.0, 1000.0, 1000.0]";
        assert!(text.contains(old));
        let dir = std::env::temp_dir().join(format!("hf_plantcfg_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("plant.toml");
        std::fs::write(
            &f,
            text.replace(old, &format!("{}, 500.0]", &old[..old.len() - 1])),
        )
        .unwrap();
        let e = PlantConfig::load(&f).unwrap_err();
        assert!(
            e.key.ends_with("low_frequency_time_constants_s") && e.reason.contains("exactly 3"),
            "{e}"
        );
    }

    #[test]
    fn the_controllers_vessel_model_is_the_plants_inertia_and_wind_bit_for_bit() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let vessel = shared_types::config::VesselConfig::load(
            &root.join("config/vessels/shuttle_tanker.toml"),
        )
        .unwrap();
        let plant = root.join("config/plant/shuttle_tanker.toml");
        let c = PlantConfig::load(&plant).unwrap();
        let db =
            vessel_model::HydroDatabase::load(&c.hydrodynamics, c.base(), &vessel.mass).unwrap();
        let m = vessel_model::VesselModel::load(&vessel, &plant).unwrap();
        assert_eq!(
            m.inertia.map(f64::to_bits),
            vessel_model::low_frequency_inertia(&vessel, &db).map(f64::to_bits)
        );
        assert_eq!(m.wind, c.wind);
    }
}
