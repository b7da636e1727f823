//! The particles of a frame as files for ParaView, Houdini and Blender: legacy VTK (binary)
//! or PLY (binary), with velocity (m/s), density (kg/m³), pressure (Pa) and id per particle.

use sph_core::Simulation;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// The particle file format of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Export {
    /// Legacy VTK polydata (`.vtk`), big-endian binary, as the format requires.
    Vtk,
    /// PLY (`.ply`), little-endian binary.
    Ply,
    /// No particle files.
    None,
}

impl Export {
    /// The file extension, None for no files.
    pub fn extension(self) -> Option<&'static str> {
        match self {
            Self::Vtk => Some("vtk"),
            Self::Ply => Some("ply"),
            Self::None => None,
        }
    }

    /// Writes the particles of `sim` to `path` in this format.
    pub fn write(self, sim: &Simulation, path: &Path) -> std::io::Result<()> {
        let mut w = BufWriter::new(File::create(path)?);
        match self {
            Self::Vtk => vtk(sim, &mut w)?,
            Self::Ply => ply(sim, &mut w)?,
            Self::None => {}
        }
        w.flush()
    }
}

fn vtk(sim: &Simulation, w: &mut impl Write) -> std::io::Result<()> {
    let n = sim.len();
    write!(
        w,
        "# vtk DataFile Version 3.0\nsphfluid particles at t = {} s\nBINARY\n\
         DATASET POLYDATA\nPOINTS {n} float\n",
        sim.time()
    )?;
    for p in sim.positions() {
        for v in p.to_array() {
            w.write_all(&v.to_be_bytes())?;
        }
    }
    write!(w, "\nVERTICES {n} {}\n", 2 * n)?;
    for i in 0..n as u32 {
        w.write_all(&1u32.to_be_bytes())?;
        w.write_all(&i.to_be_bytes())?;
    }
    write!(w, "\nPOINT_DATA {n}\nVECTORS velocity float\n")?;
    for v in sim.velocities() {
        for c in v.to_array() {
            w.write_all(&c.to_be_bytes())?;
        }
    }
    for (name, values) in [("density", sim.densities()), ("pressure", sim.pressures())] {
        write!(w, "\nSCALARS {name} float 1\nLOOKUP_TABLE default\n")?;
        for v in values {
            w.write_all(&v.to_be_bytes())?;
        }
    }
    write!(w, "\nSCALARS id unsigned_int 1\nLOOKUP_TABLE default\n")?;
    for id in sim.ids() {
        w.write_all(&id.to_be_bytes())?;
    }
    writeln!(w)
}

fn ply(sim: &Simulation, w: &mut impl Write) -> std::io::Result<()> {
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment sphfluid particles at t = {} s\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         property float vx\nproperty float vy\nproperty float vz\nproperty float density\n\
         property float pressure\nproperty uint id\nend_header\n",
        sim.time(),
        sim.len()
    )?;
    let fields = sim
        .positions()
        .iter()
        .zip(sim.velocities())
        .zip(sim.densities().iter().zip(sim.pressures()))
        .zip(sim.ids());
    for (((p, v), (rho, pressure)), id) in fields {
        for c in [p.x, p.y, p.z, v.x, v.y, v.z, *rho, *pressure] {
            w.write_all(&c.to_le_bytes())?;
        }
        w.write_all(&id.to_le_bytes())?;
    }
    Ok(())
}
