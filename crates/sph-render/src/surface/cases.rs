//! The marching-cubes case table, built by walking the faces of the cube.
//!
//! Each face of a cell decides its own segments from its own four corners alone, always
//! separating inside corners that touch only diagonally. The cell on the other side of that face
//! sees the same four values and makes the same decision, so the surface never cracks between
//! cells. Within a cell the segments chain into closed loops (every crossed edge lies on two
//! faces, entering one and leaving the other), and each loop is fanned into triangles. Segments
//! run from where the face's counter-clockwise boundary enters the inside to where it leaves,
//! which orients every triangle counter-clockwise seen from outside the fluid.

use std::sync::LazyLock;

/// Corner `c` of a cell sits at offset `(c & 1, c >> 1 & 1, c >> 2 & 1)`.
pub(crate) fn corner_offset(c: usize) -> [usize; 3] {
    [c & 1, (c >> 1) & 1, (c >> 2) & 1]
}

/// The 12 edges as (lower corner, axis 0/1/2).
pub(crate) const EDGES: [(usize, usize); 12] = [
    (0, 0),
    (2, 0),
    (4, 0),
    (6, 0),
    (0, 1),
    (1, 1),
    (4, 1),
    (5, 1),
    (0, 2),
    (1, 2),
    (2, 2),
    (3, 2),
];

/// The corner at the other end of edge `e`.
pub(crate) fn edge_end(e: usize) -> usize {
    let (c, axis) = EDGES[e];
    c | (1 << axis)
}

fn edge_between(a: usize, b: usize) -> usize {
    let (lo, hi) = (a.min(b), a.max(b));
    let axis = (hi ^ lo).trailing_zeros() as usize;
    EDGES
        .iter()
        .position(|&e| e == (lo, axis))
        .expect("corners of one face edge differ in one bit")
}

/// The six faces, corners in counter-clockwise order seen from outside the cell.
fn faces() -> [[usize; 4]; 6] {
    let mut faces = [[0; 4]; 6];
    for axis in 0..3 {
        for side in 0..2 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = side << axis;
            let mut quad = [
                base,
                base | (1 << u),
                base | (1 << u) | (1 << v),
                base | (1 << v),
            ];
            // (u, v, axis) is right-handed, so this order faces +axis: reverse it on the low side.
            if side == 0 {
                quad.reverse();
            }
            faces[axis * 2 + side] = quad;
        }
    }
    faces
}

/// Triangles (as edge triples) for each of the 256 inside/outside patterns of the corners.
pub(crate) static TRIANGLES: LazyLock<Vec<Vec<[u8; 3]>>> =
    LazyLock::new(|| (0..256).map(case_triangles).collect());

fn case_triangles(case: usize) -> Vec<[u8; 3]> {
    let inside = |c: usize| case >> c & 1 == 1;
    let mut next = [usize::MAX; 12];
    for face in faces() {
        face_segments(face, inside, &mut next);
    }
    let mut seen = [false; 12];
    let mut triangles = Vec::new();
    for start in 0..12 {
        if next[start] == usize::MAX || seen[start] {
            continue;
        }
        let mut ring = Vec::new();
        let mut e = start;
        while !seen[e] {
            seen[e] = true;
            ring.push(e as u8);
            e = next[e];
        }
        for i in 1..ring.len() - 1 {
            triangles.push([ring[0], ring[i], ring[i + 1]]);
        }
    }
    triangles
}

/// Links, on one face, each edge where the boundary walk enters the inside to the edge where
/// that run of inside corners ends.
fn face_segments(face: [usize; 4], inside: impl Fn(usize) -> bool, next: &mut [usize; 12]) {
    let edge = |k: usize| edge_between(face[k % 4], face[(k + 1) % 4]);
    let enters = |k: usize| !inside(face[k % 4]) && inside(face[(k + 1) % 4]);
    let leaves = |k: usize| inside(face[k % 4]) && !inside(face[(k + 1) % 4]);
    for k in (0..4).filter(|&k| enters(k)) {
        let exit = (k + 1..k + 4)
            .find(|&j| leaves(j))
            .expect("a run of inside corners that is entered is also left");
        next[edge(k)] = edge(exit);
    }
}
