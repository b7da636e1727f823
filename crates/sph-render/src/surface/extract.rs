//! Marching cubes block by block, then one weld of the vertices blocks share.

use super::cases::{EDGES, TRIANGLES, corner_offset, edge_end};
use super::field::{BLOCK, Blocks, Grid, SIDE, block_field, block_of_key};
use crate::trimesh::TriangleMesh;
use glam::{IVec3, Vec3};
use rayon::prelude::*;
use std::collections::HashMap;

/// One block's piece of the surface: vertices keyed by their global grid edge.
struct Piece {
    keys: Vec<u64>,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
}

/// A block's field and where it sits.
struct BlockField<'a> {
    grid: &'a Grid,
    /// Global index of stored point 0.
    first: IVec3,
    values: Vec<f32>,
}

impl BlockField<'_> {
    fn index(&self, global: IVec3) -> usize {
        let l = global - self.first;
        ((l.z * SIDE + l.y) * SIDE + l.x) as usize
    }

    fn value(&self, global: IVec3) -> f32 {
        self.values[self.index(global)]
    }

    /// Central-difference gradient at a block point (the stored margin covers the neighbours).
    fn gradient(&self, g: IVec3) -> Vec3 {
        let d = |axis: IVec3| self.value(g + axis) - self.value(g - axis);
        Vec3::new(d(IVec3::X), d(IVec3::Y), d(IVec3::Z)) / (2.0 * self.grid.cell)
    }
}

pub(crate) fn polygonise(grid: &Grid, blocks: &Blocks, positions: &[Vec3]) -> TriangleMesh {
    let pieces: Vec<Piece> = (0..blocks.len())
        .into_par_iter()
        .map(|b| {
            let block = block_of_key(blocks.keys[b]);
            let field = BlockField {
                grid,
                first: block * BLOCK - 1,
                values: block_field(grid, block, blocks.particles_of(b), positions),
            };
            march(&field, block)
        })
        .collect();
    weld(pieces)
}

fn march(field: &BlockField<'_>, block: IVec3) -> Piece {
    let mut piece = Piece {
        keys: Vec::new(),
        positions: Vec::new(),
        normals: Vec::new(),
        triangles: Vec::new(),
    };
    let mut local: HashMap<u64, u32> = HashMap::new();
    let base = block * BLOCK;
    for z in 0..BLOCK {
        for y in 0..BLOCK {
            for x in 0..BLOCK {
                let cell = base + IVec3::new(x, y, z);
                let case = (0..8).fold(0usize, |case, c| {
                    let inside = field.value(cell + offset(c)) > field.grid.iso;
                    case | usize::from(inside) << c
                });
                for tri in &TRIANGLES[case] {
                    let corners =
                        tri.map(|e| vertex(field, cell, e as usize, &mut piece, &mut local));
                    piece.triangles.push(corners);
                }
            }
        }
    }
    piece
}

fn offset(c: usize) -> IVec3 {
    let [x, y, z] = corner_offset(c);
    IVec3::new(x as i32, y as i32, z as i32)
}

/// The local index of the vertex on edge `e` of `cell`, made on first use.
fn vertex(
    field: &BlockField<'_>,
    cell: IVec3,
    e: usize,
    piece: &mut Piece,
    local: &mut HashMap<u64, u32>,
) -> u32 {
    let (c0, axis) = EDGES[e];
    let (a, b) = (cell + offset(c0), cell + offset(edge_end(e)));
    let key = edge_key(a, axis);
    *local.entry(key).or_insert_with(|| {
        let (va, vb) = (field.value(a), field.value(b));
        let t = (field.grid.iso - va) / (vb - va);
        let (pa, pb) = (field.grid.local_point(a), field.grid.local_point(b));
        let gradient = field.gradient(a).lerp(field.gradient(b), t);
        // The fraction falls outward, so the outward normal is against its gradient; where the
        // interpolated gradient vanishes, the edge itself points from inside to outside.
        let along = if va > vb { pb - pa } else { pa - pb };
        let normal = (-gradient).try_normalize().unwrap_or(along.normalize());
        piece.keys.push(key);
        piece.positions.push(field.grid.origin + pa.lerp(pb, t));
        piece.normals.push(normal);
        (piece.keys.len() - 1) as u32
    })
}

/// Point indices are below 2²⁰ (see `field`): 20 bits per axis and 2 for the edge's axis.
fn edge_key(lower: IVec3, axis: usize) -> u64 {
    ((lower.x as u64) << 42) | ((lower.y as u64) << 22) | ((lower.z as u64) << 2) | axis as u64
}

/// Joins the pieces, giving each grid edge one vertex (blocks compute identical ones for the
/// edges they share).
fn weld(pieces: Vec<Piece>) -> TriangleMesh {
    let mut all: Vec<(u64, u32, u32)> = pieces
        .iter()
        .enumerate()
        .flat_map(|(p, piece)| {
            piece
                .keys
                .iter()
                .enumerate()
                .map(move |(v, &k)| (k, p as u32, v as u32))
        })
        .collect();
    all.par_sort_unstable();
    let mut remap: Vec<Vec<u32>> = pieces.iter().map(|p| vec![0; p.keys.len()]).collect();
    let (mut positions, mut normals) = (Vec::new(), Vec::new());
    let mut previous = None;
    for &(key, p, v) in &all {
        let piece = &pieces[p as usize];
        if previous != Some(key) {
            previous = Some(key);
            positions.push(piece.positions[v as usize]);
            normals.push(piece.normals[v as usize]);
        } else {
            debug_assert_eq!(
                positions.last(),
                Some(&piece.positions[v as usize]),
                "blocks disagree on a shared vertex"
            );
        }
        remap[p as usize][v as usize] = (positions.len() - 1) as u32;
    }
    let indices = pieces
        .iter()
        .zip(&remap)
        .flat_map(|(piece, map)| piece.triangles.iter().map(|t| t.map(|v| map[v as usize])))
        .collect();
    TriangleMesh::from_parts(positions, normals, indices)
}
