//! A hydrodynamic database cut short (a copy interrupted, a disk full while it was written) is
//! refused by every command that loads a vessel — `holdfast sim` and `holdfast campaign`, not
//! only `plant check` — naming the file and the line, before anything runs on it.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use common::*;

/// Where a file is cut.
#[derive(Clone, Copy, Debug)]
enum Cut {
    /// In the middle of a row, 70 % into the file, as an interrupted write leaves it.
    MidRow,
    /// After the last row of a period, 70 % into the file: no row is incomplete.
    AtAPeriod,
}

fn cut(bytes: &[u8], how: Cut) -> Vec<u8> {
    let text = std::str::from_utf8(bytes).unwrap();
    let at = text.len() * 7 / 10;
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let line_end = line_start + text[line_start..].find('\n').unwrap();
    match how {
        Cut::MidRow => bytes[..(line_start + line_end) / 2].to_vec(),
        Cut::AtAPeriod => {
            // Through the end of the last row of the period this line belongs to.
            let period = text[line_start..].split_whitespace().next().unwrap();
            let mut end = line_end + 1;
            for l in text[end..].split_inclusive('\n') {
                if l.split_whitespace().next() != Some(period) {
                    break;
                }
                end += l.len();
            }
            bytes[..end].to_vec()
        }
    }
}

/// A copy of the bundled tanker's database and plant file in `dir`, with `<stem>.<ext>` cut.
/// Returns the plant file.
fn plant_with_cut_file(dir: &Path, ext: &str, how: Cut) -> PathBuf {
    let data = dir.join("data");
    std::fs::create_dir_all(&data).unwrap();
    for e in ["1", "3", "hst", "8"] {
        let bytes = std::fs::read(repo(&format!("data/hydro/shuttle_tanker/tanker.{e}"))).unwrap();
        let kept = if e == ext { cut(&bytes, how) } else { bytes };
        std::fs::write(data.join(format!("tanker.{e}")), kept).unwrap();
    }
    let plant = std::fs::read_to_string(repo("config/plant/shuttle_tanker.toml"))
        .unwrap()
        .replace("../../data/hydro/shuttle_tanker/tanker", "data/tanker");
    let file = dir.join("plant.toml");
    std::fs::write(&file, plant).unwrap();
    file
}

/// "<dir>/data/tanker.<ext>:<line>:" with the line > 0, found in `text`.
fn names_file_and_line(text: &str, dir: &Path, ext: &str) -> bool {
    let prefix = format!(
        "{}:",
        dir.join("data").join(format!("tanker.{ext}")).display()
    );
    text.split(&prefix).skip(1).any(|rest| {
        rest.split(':')
            .next()
            .and_then(|l| l.parse::<usize>().ok())
            .is_some_and(|l| l > 0)
    })
}

#[test]
fn a_cut_database_is_refused_by_sim_and_campaign_with_file_and_line() {
    for (ext, how) in ["1", "3", "8"]
        .into_iter()
        .flat_map(|e| [(e, Cut::MidRow), (e, Cut::AtAPeriod)])
    {
        let ext_how = format!("{ext} {how:?}");
        let ext = &ext_how;
        let file_ext = ext.split(' ').next().unwrap();
        let dir = temp_dir(&format!("cut_{file_ext}"));
        let plant = plant_with_cut_file(&dir, file_ext, how);

        // The sim set: refused before it runs, naming the file and line.
        let set = dir.join("set.toml");
        let text = std::fs::read_to_string(write_sim_set(&dir, 20.0, 10.0))
            .unwrap()
            .replace(
                &repo("config/plant/shuttle_tanker.toml")
                    .display()
                    .to_string(),
                &plant.display().to_string(),
            );
        std::fs::write(&set, text).unwrap();
        let prefix = unique_prefix(&format!("cut_{file_ext}"));
        let mut cmd = Command::new(holdfast());
        cmd.args([
            "sim",
            "--set",
            set.to_str().unwrap(),
            "--ipc-prefix",
            &prefix,
        ]);
        let mut w = Watched::spawn(cmd);
        let status = w
            .wait_exit(Duration::from_secs(60))
            .unwrap_or_else(|| panic!(".{ext}: sim did not exit: {}", w.output()));
        let out = w.output();
        assert!(!status.success(), ".{ext}: {out}");
        assert!(names_file_and_line(&out, &dir, file_ext), ".{ext}: {out}");
        assert!(!out.contains("running; Ctrl-C stops it"), ".{ext}: {out}");

        // A campaign: refused before any run is made.
        let scenario = dir.join("s.toml");
        std::fs::write(
            &scenario,
            "name = \"cut\"\nduration_s = 30.0\ntransient_s = 0.0\n",
        )
        .unwrap();
        let campaign = dir.join("c.toml");
        std::fs::write(
            &campaign,
            format!(
                "name = \"cut\"\nscenario = \"{}\"\ncontroller_params = \"{}\"\nduration_s = 30.0\n[directions]\nfrom_deg = 0.0\nto_deg = 90.0\nstep_deg = 90.0\n",
                scenario.display(),
                repo("config/controller/shuttle_tanker.toml").display()
            ),
        )
        .unwrap();
        let out_dir = dir.join("out");
        let o = Command::new(holdfast())
            .current_dir(repo(""))
            .args(["campaign", campaign.to_str().unwrap(), "--out"])
            .arg(&out_dir)
            .arg("--plant-config")
            .arg(&plant)
            .output()
            .unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!o.status.success(), ".{ext}: {text}");
        assert!(names_file_and_line(&text, &dir, file_ext), ".{ext}: {text}");
        let made = std::fs::read_dir(out_dir.join("recordings"))
            .map(|d| d.count())
            .unwrap_or(0);
        assert_eq!(made, 0, ".{ext}: no run is made on a cut database");
    }
}
