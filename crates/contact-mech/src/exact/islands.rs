//! Contact islands: 4-connected components of the contact cells.

/// Number of 4-connected components of the cells where `mask` is true, on a grid of `ny`
/// rows of `nx` (row-major). With `periodic`, the first and last column (row) are
/// neighbours, so an island that crosses the edge of a periodic cell counts once.
pub(crate) fn count_islands(mask: &[bool], nx: usize, ny: usize, periodic: bool) -> usize {
    debug_assert_eq!(mask.len(), nx * ny);
    let mut seen = vec![false; mask.len()];
    let mut stack = Vec::new();
    let mut islands = 0;
    for start in 0..mask.len() {
        if !mask[start] || seen[start] {
            continue;
        }
        islands += 1;
        seen[start] = true;
        stack.push(start);
        while let Some(k) = stack.pop() {
            let (i, j) = (k % nx, k / nx);
            let mut visit = |ii: usize, jj: usize| {
                let m = jj * nx + ii;
                if mask[m] && !seen[m] {
                    seen[m] = true;
                    stack.push(m);
                }
            };
            if i > 0 {
                visit(i - 1, j);
            } else if periodic && nx > 1 {
                visit(nx - 1, j);
            }
            if i + 1 < nx {
                visit(i + 1, j);
            } else if periodic && nx > 1 {
                visit(0, j);
            }
            if j > 0 {
                visit(i, j - 1);
            } else if periodic && ny > 1 {
                visit(i, ny - 1);
            }
            if j + 1 < ny {
                visit(i, j + 1);
            } else if periodic && ny > 1 {
                visit(i, 0);
            }
        }
    }
    islands
}

#[cfg(test)]
mod tests {
    use super::count_islands;

    fn grid(rows: &[&str]) -> (Vec<bool>, usize, usize) {
        let nx = rows[0].len();
        let mask = rows
            .iter()
            .flat_map(|r| r.bytes().map(|b| b == b'#'))
            .collect();
        (mask, nx, rows.len())
    }

    #[test]
    fn four_connectivity_not_eight() {
        let (m, nx, ny) = grid(&["#...", ".#..", "..##", "...."]);
        // The diagonal neighbours are separate islands; the pair in row 2 is one.
        assert_eq!(count_islands(&m, nx, ny, false), 3);
    }

    #[test]
    fn periodic_edges_join() {
        let (m, nx, ny) = grid(&["#..#", "....", "....", "#..."]);
        assert_eq!(count_islands(&m, nx, ny, false), 3);
        // Wrapping joins (0,0)-(3,0) across x and (0,0)-(0,3) across y.
        assert_eq!(count_islands(&m, nx, ny, true), 1);
    }

    #[test]
    fn empty_and_full() {
        let (m, nx, ny) = grid(&["....", "...."]);
        assert_eq!(count_islands(&m, nx, ny, true), 0);
        let (m, nx, ny) = grid(&["####", "####"]);
        assert_eq!(count_islands(&m, nx, ny, false), 1);
    }
}
