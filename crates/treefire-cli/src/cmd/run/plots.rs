//! The `plots` export of `treefire run`: PNG plots of the metrics rows over
//! simulated time, written into `plots/` at the end of the run:
//! `mass.png` (wood, leaf and total mass, kg), `mass_loss_rate.png` (kg s⁻¹),
//! `temperatures.png` (max and mean surface, max air, °C) and
//! `burning_fraction.png` (burning and charred fraction of the bark area, %).

use std::path::Path;

use anyhow::{Context, Result};
use treefire::metrics::MetricsRow;

use crate::plot::{line_plot, Series};

/// One series of `rows`: (time, f(row)).
fn series<'a>(label: &'a str, rows: &[MetricsRow], f: impl Fn(&MetricsRow) -> f64) -> Series<'a> {
    Series { label, points: rows.iter().map(|r| (r.time_s, f(r))).collect() }
}

/// Writes the four plots into `dir` (created).
pub fn write_plots(dir: &Path, rows: &[MetricsRow]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create folder", dir.display()))?;
    let t = "simulated time (s)";
    line_plot(
        &dir.join("mass.png"),
        "Mass",
        t,
        "kg",
        &[
            series("wood", rows, |r| r.wood_mass_kg),
            series("leaves", rows, |r| r.leaf_mass_kg),
            series("total", rows, |r| r.wood_mass_kg + r.leaf_mass_kg),
        ],
    )?;
    line_plot(
        &dir.join("mass_loss_rate.png"),
        "Mass-loss rate",
        t,
        "kg/s",
        &[series("wood + leaves", rows, |r| r.mass_loss_rate_kg_s)],
    )?;
    line_plot(
        &dir.join("temperatures.png"),
        "Temperatures",
        t,
        "°C",
        &[
            series("max surface", rows, |r| r.max_surface_temp_c),
            series("mean surface", rows, |r| r.mean_surface_temp_c),
            series("max air", rows, |r| r.max_air_temp_c),
        ],
    )?;
    line_plot(
        &dir.join("burning_fraction.png"),
        "Burning and charred bark",
        t,
        "% of bark area",
        &[
            series("burning", rows, |r| 100.0 * r.burning_fraction),
            series("charred", rows, |r| 100.0 * r.charred_fraction),
        ],
    )
}
