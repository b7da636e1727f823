//! Pareto frontiers of error against cost, and the best setting within a budget.

/// The indices of the points no other point beats (none at most as costly and at most as
/// wrong, and better in one), sorted by cost. A point is `(cost, error)`; points with a
/// non-finite coordinate are left out.
pub fn frontier(points: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].0.is_finite() && points[i].1.is_finite())
        .collect();
    order.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[a].1.total_cmp(&points[b].1))
            .then(a.cmp(&b))
    });
    let mut best = f64::INFINITY;
    order
        .into_iter()
        .filter(|&i| {
            let better = points[i].1 < best;
            best = best.min(points[i].1);
            better
        })
        .collect()
}

/// The most accurate point that costs at most `budget` (the cheaper of equals), if any does.
pub fn best_within(points: &[(f64, f64)], budget: f64) -> Option<usize> {
    frontier(points)
        .into_iter()
        .take_while(|&i| points[i].0 <= budget)
        .last()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frontier_keeps_only_undominated_points() {
        let p = [
            (1.0, 0.5),
            (2.0, 0.6),
            (2.0, 0.2),
            (3.0, 0.2),
            (4.0, 0.1),
            (f64::NAN, 0.0),
            (0.5, f64::INFINITY),
        ];
        assert_eq!(frontier(&p), vec![0, 2, 4]);
        assert_eq!(best_within(&p, 0.9), None);
        assert_eq!(best_within(&p, 3.5), Some(2));
        assert_eq!(best_within(&p, 100.0), Some(4));
    }
}
