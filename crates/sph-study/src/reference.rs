//! The Martin & Moyce (1952) measurements the dam break is scored against, shipped with the
//! crate as the CSV files of `../shared/reference/` (headers and sources kept).

/// Surge front `Z = z/a` against `T = t √(2g/a)`, both transcriptions of the paper's table.
const FRONT: &str = include_str!("../data/martin_moyce_1952_n2_a2.25in_front_table.csv");
/// Residual column height `H = η/(2a)` against `τ = t √(g/a)`.
const HEIGHT: &str = include_str!("../data/martin_moyce_1952_n2_a2.25in_height_table.csv");

/// The rows of a reference CSV after its `#` header and column names, as (x, y) from the last
/// two columns.
fn rows(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .filter_map(|l| {
            let mut cols = l.rsplit(',');
            let y = cols.next()?.trim().parse().ok()?;
            let x = cols.next()?.trim().parse().ok()?;
            Some((x, y))
        })
        .collect()
}

/// `(T, Z)` pairs of the surge front, both sources, `T ≤ t_max`.
pub fn front(t_max: f64) -> Vec<(f64, f64)> {
    rows(FRONT).into_iter().filter(|r| r.0 <= t_max).collect()
}

/// `(τ, H)` pairs of the residual height, `τ ≤ tau_max`.
pub fn height(tau_max: f64) -> Vec<(f64, f64)> {
    rows(HEIGHT)
        .into_iter()
        .filter(|r| r.0 <= tau_max)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tables_parse_whole() {
        // 15 rows from one transcription, 14 (with T = 0) from the other; 17 heights.
        assert_eq!(front(10.0).len(), 29);
        assert_eq!(height(10.0).len(), 17);
        assert_eq!(front(10.0)[0], (0.41, 1.11));
        assert_eq!(height(10.0)[16], (7.4, 0.06));
    }
}
