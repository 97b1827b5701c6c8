//! Reading a cell's edges: its neighbours (edges of positive length on a bisector), its
//! contact with the boundary of Q, and the small sort the neighbour lists use.

use super::EdgeSource;
use super::cell::SMALL_SORT;
use crate::Point;

pub(super) fn edge_length2(vertices: &[Point], k: usize) -> f64 {
    let k1 = if k + 1 == vertices.len() { 0 } else { k + 1 };
    (vertices[k1] - vertices[k]).norm_squared()
}

/// Append the cell's neighbours (sorted) to `out`; with `short = Some((i, list))`, also
/// push `(i, j)` to the list for every edge with j between `tol` and `2 tol` long.
pub(super) fn neighbors_of(
    vertices: &[Point],
    sources: &[EdgeSource],
    tol: f64,
    out: &mut Vec<usize>,
    mut short: Option<(usize, &mut Vec<(usize, usize)>)>,
) {
    let start = out.len();
    let tol2 = tol * tol;
    let m = vertices.len();
    let sources = &sources[..m];
    for k in 0..m {
        if let EdgeSource::Generator(j) = sources[k] {
            let b = if k + 1 < m {
                vertices[k + 1]
            } else {
                vertices[0]
            };
            let len2 = (b - vertices[k]).norm_squared();
            if len2 > tol2 {
                out.push(j);
                if len2 <= 4.0 * tol2
                    && let Some((i, list)) = short.as_mut()
                {
                    list.push((*i, j));
                }
            }
        }
    }
    sort_neighbors(out, start);
}

/// Sort `out[start..]` (a cell's neighbours: about six) and drop duplicates (defensive:
/// a half-plane contributes one edge to a convex cell). Up to eight entries are padded to
/// eight and sorted by a fixed network of branch-free compare-exchanges: the order of
/// neighbour indices is random, so a comparison sort's branches would mispredict about
/// once per entry. Longer lists by insertion, or by the standard library's in-place
/// sort above [`SMALL_SORT`] entries.
pub(super) fn sort_neighbors(out: &mut Vec<usize>, start: usize) {
    let n = out.len() - start;
    let mut dup = false;
    if n <= 8 {
        // Pad with eight sentinels (a fixed-size copy: no call) and sort the first eight.
        out.extend_from_slice(&[usize::MAX; 8]);
        let mut w: [usize; 8] = out[start..start + 8].try_into().expect("eight entries");
        let [
            mut a0,
            mut a1,
            mut a2,
            mut a3,
            mut a4,
            mut a5,
            mut a6,
            mut a7,
        ] = w;
        // Batcher's 19-comparator network for eight inputs, unrolled.
        macro_rules! cx {
            ($x:ident, $y:ident) => {
                let (lo, hi) = ($x.min($y), $x.max($y));
                $x = lo;
                $y = hi;
            };
        }
        cx!(a0, a1);
        cx!(a2, a3);
        cx!(a4, a5);
        cx!(a6, a7);
        cx!(a0, a2);
        cx!(a1, a3);
        cx!(a4, a6);
        cx!(a5, a7);
        cx!(a1, a2);
        cx!(a5, a6);
        cx!(a0, a4);
        cx!(a3, a7);
        cx!(a1, a5);
        cx!(a2, a6);
        cx!(a1, a4);
        cx!(a3, a6);
        cx!(a2, a4);
        cx!(a3, a5);
        cx!(a3, a4);
        w = [a0, a1, a2, a3, a4, a5, a6, a7];
        for k in 1..8 {
            dup |= (w[k] == w[k - 1]) & (w[k] != usize::MAX);
        }
        out[start..start + 8].copy_from_slice(&w);
        out.truncate(start + n);
    } else {
        let list = &mut out[start..];
        if n > SMALL_SORT {
            list.sort_unstable();
        } else {
            for k in 1..n {
                let item = list[k];
                let mut m = k;
                while m > 0 && item < list[m - 1] {
                    list[m] = list[m - 1];
                    m -= 1;
                }
                list[m] = item;
            }
        }
        dup = list.windows(2).any(|w| w[0] == w[1]);
    }
    if dup {
        let mut w = start;
        for r in start..out.len() {
            if w == start || out[w - 1] != out[r] {
                out[w] = out[r];
                w += 1;
            }
        }
        out.truncate(w);
    }
}

pub(super) fn touches_boundary(vertices: &[Point], sources: &[EdgeSource], tol: f64) -> bool {
    sources
        .iter()
        .enumerate()
        .any(|(k, s)| matches!(s, EdgeSource::Boundary(_)) && edge_length2(vertices, k) > tol * tol)
}

#[cfg(test)]
mod tests {
    use super::sort_neighbors;

    #[test]
    fn small_sort_sorts() {
        let check = |v: Vec<usize>| {
            let mut out = vec![7, 7];
            out.extend_from_slice(&v);
            let mut w = v.clone();
            sort_neighbors(&mut out, 2);
            w.sort_unstable();
            w.dedup();
            assert_eq!(out[..2], [7, 7]);
            assert_eq!(out[2..], w[..]);
        };
        // Every 0/1 input of every length up to 8 (the 0-1 principle), distinct and
        // repeated entries, and longer lists.
        for n in 0..=8usize {
            for bits in 0..1u32 << n {
                check((0..n).map(|k| ((bits >> k) & 1) as usize).collect());
                check((0..n).map(|k| 2 * k + ((bits >> k) & 1) as usize).collect());
            }
        }
        check((0..40).map(|k| (k * 7919) % 41).collect());
        check((0..40).map(|k| (k * 7919) % 13).collect());
    }
}
