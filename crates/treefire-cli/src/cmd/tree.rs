//! `treefire tree …`: info, generate, convert.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Subcommand;
use treefire::export::write_atomic;
use treefire::model::TreeModel;
use treefire::params::Params;
use treefire::tree::generate::{generate, GeneratorSpec, Preset};
use treefire::tree::to_json_string;
use treefire::tree::{load_with, LoadOptions, TreeFormat, Units};

#[derive(Subcommand)]
pub enum TreeCommand {
    /// Counts, size and mass of a tree file (any supported format).
    Info {
        /// The tree file (.json, .obj, TreeQSM cyl_data_*.txt, .mtg).
        file: PathBuf,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Read as this format instead of detecting it (json, obj, treeqsm, mtg).
        #[arg(long)]
        format: Option<String>,
        /// Units of the file's coordinates and diameters, LENGTH or LENGTH,DIAMETER
        /// (m, dm, cm, mm; e.g. cm,mm), overriding what the file says (docs/formats.md).
        #[arg(long, value_name = "UNITS", value_parser = parse_units)]
        units: Option<Units>,
    },
    /// Generate a tree from a preset and write it as treefire JSON.
    Generate {
        /// fir, deciduous, bush or stick.
        #[arg(long)]
        preset: String,
        /// Random seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Target particle (node) count.
        #[arg(long)]
        particles: Option<usize>,
        /// Target leaf count.
        #[arg(long)]
        leaves: Option<usize>,
        /// Stick length, m (preset stick).
        #[arg(long)]
        length: Option<f32>,
        /// Stick radius, m (preset stick).
        #[arg(long)]
        radius: Option<f32>,
        /// Stick tilt from vertical, degrees (preset stick).
        #[arg(long)]
        tilt: Option<f32>,
        /// Output file (.json).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Convert any supported tree file to treefire JSON.
    Convert {
        /// Input tree file.
        input: PathBuf,
        /// Output file (.json).
        #[arg(short, long)]
        output: PathBuf,
        /// Read as this format instead of detecting it.
        #[arg(long)]
        format: Option<String>,
        /// Units of the file's coordinates and diameters, LENGTH or LENGTH,DIAMETER (e.g. cm,mm).
        #[arg(long, value_name = "UNITS", value_parser = parse_units)]
        units: Option<Units>,
    },
}

pub fn run(cmd: TreeCommand) -> Result<()> {
    match cmd {
        TreeCommand::Info { file, json, format, units } => info(&file, json, format.as_deref(), units),
        TreeCommand::Generate { preset, seed, particles, leaves, length, radius, tilt, output } => {
            let preset: Preset = preset.parse().map_err(|e| anyhow::anyhow!("--preset: {e}"))?;
            let mut spec = GeneratorSpec::new(preset, seed);
            spec.particles = particles;
            spec.leaves = leaves;
            if let Some(l) = length {
                spec.stick.length = l;
            }
            if let Some(r) = radius {
                spec.stick.radius = r;
            }
            if let Some(t) = tilt {
                spec.stick.tilt_deg = t;
            }
            let graph = generate(&spec)?;
            write_json(&output, &to_json_string(&graph))?;
            eprintln!("wrote {} ({} nodes, {} leaves)", output.display(), graph.len(), graph.leaves().len());
            Ok(())
        }
        TreeCommand::Convert { input, output, format, units } => {
            let loaded = load_tree(&input, format.as_deref(), units)?;
            for w in &loaded.warnings {
                eprintln!("warning: {}: {w}", input.display());
            }
            write_json(&output, &to_json_string(&loaded.graph))?;
            eprintln!("wrote {} ({} nodes)", output.display(), loaded.graph.len());
            Ok(())
        }
    }
}

fn parse_format(name: &str) -> Result<TreeFormat> {
    Ok(match name.to_ascii_lowercase().as_str() {
        "json" => TreeFormat::Json,
        "obj" => TreeFormat::Obj,
        "treeqsm" | "qsm" => TreeFormat::TreeQsm,
        "mtg" => TreeFormat::Mtg,
        other => bail!("--format: unknown tree format `{other}` (expected json, obj, treeqsm or mtg)"),
    })
}

fn load_tree(path: &Path, format: Option<&str>, units: Option<Units>) -> Result<treefire::tree::LoadedTree> {
    let format = format.map(parse_format).transpose()?;
    Ok(load_with(path, &LoadOptions { format, units: units.unwrap_or_default() })?)
}

fn parse_units(s: &str) -> Result<Units, String> {
    Units::parse(s)
}

fn write_json(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())?;
    Ok(())
}

fn info(file: &Path, json: bool, format: Option<&str>, units: Option<Units>) -> Result<()> {
    let loaded = load_tree(file, format, units)?;
    let params = Params::default();
    // Placed as a scene with this file and no other keys places it (root at the origin).
    let graph = treefire::world_builder::place(&loaded.graph, &treefire::scene::TreeSpec::default());
    let model = TreeModel::build(graph, &params.mesh, params.combustion.rho)
        .with_context(|| format!("{}: building the branch mesh", file.display()))?;
    let stats = model.stats(loaded.warnings);
    if json {
        println!("{}", serde_json::to_string_pretty(&stats)?);
        return Ok(());
    }
    let v = |a: [f32; 3]| format!("({:.3}, {:.3}, {:.3})", a[0], a[1], a[2]);
    println!("file             {}", file.display());
    println!("format           {}", loaded.format.name());
    println!("nodes            {}", stats.nodes);
    println!("particles        {}", stats.particles);
    println!("rod elements     {}", stats.elements);
    println!("mesh vertices    {}", stats.vertices);
    println!("mesh triangles   {}", stats.triangles);
    println!("leaves           {}", stats.leaves);
    println!("height           {:.3} m", stats.height_m);
    println!("bounds min       {} m", v(stats.bbox_min));
    println!("bounds max       {} m", v(stats.bbox_max));
    println!(
        "wood mass        {:.4} kg ({:.3} L at {} kg/m³; the run's initial wood_mass_kg)",
        stats.wood_mass_kg,
        stats.wood_volume_m3 * 1e3,
        stats.wood_density_kg_m3
    );
    println!("surface area     {:.4} m²", stats.surface_area_m2);
    for w in &stats.warnings {
        println!("repair/warning   {w}");
    }
    Ok(())
}
