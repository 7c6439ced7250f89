//! Splitting data into convex pieces at their concave creases (the minima rule: the boundary
//! between two parts of an object lies along a concave crease, D. Hoffman and W. Richards,
//! *Parts of recognition*, Cognition 18, 1984), the seeds of an object's parts.
//!
//! 1. Each datum's normal is its [`NORMAL_K`] nearest neighbours' least-squares plane normal,
//!    oriented consistently by a walk that crosses the smallest turns first (Hoppe et al. 1992,
//!    Prim's order on `1 − |nᵢ·nⱼ|`), the whole set then flipped so that most normals point
//!    away from the data's centroid.
//! 2. Two neighbours are linked unless the surface between them is concave by more than
//!    [`CREASE`]: with unit `d = (pᵢ − pⱼ)/|pᵢ − pⱼ|`, the convexity `(nᵢ − nⱼ)·d` is positive
//!    on a convex surface, about 0 on a flat one and negative on a concave one (about −1 across
//!    a right-angled concave crease).
//! 3. A datum with an unlinked neighbour lies on a crease. The pieces are the sets of data off
//!    the creases that neighbour each other, largest first; each datum on a crease joins the
//!    piece of its nearest neighbour off one (or is a piece of its own).

use crate::math::Vec3;
use crate::query::nearest::PointIndex;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Neighbours of a datum: those its normal is fitted to and those it may be linked to.
pub const NORMAL_K: usize = 12;
/// Neighbours are not linked where the convexity `(nᵢ − nⱼ)·d` is below `−CREASE`: a concave
/// turn of about 17° between them (2 sin 8.6° ≈ 0.3). Measured on 2 000-point scans of the
/// objects of [`crate::object::synth`]: at 0.3 the cup and the snowman split into their parts
/// and the convex gallery shapes stay whole (this module's tests); at 0.5 the snowman's two
/// upper balls stay one piece.
pub const CREASE: f64 = 0.3;

/// The convex pieces of `data` (indices, largest piece first); every datum is in one piece.
pub fn convex_pieces(data: &[Vec3], index: &PointIndex) -> Vec<Vec<usize>> {
    let neighbours: Vec<Vec<usize>> = data
        .iter()
        .map(|p| {
            index
                .k_nearest(p, NORMAL_K + 1)
                .into_iter()
                .map(|(j, _)| j)
                .filter(|&j| data[j] != *p)
                .collect()
        })
        .collect();
    let normals = oriented_normals(data, &neighbours);
    // A datum with a neighbour across a concave crease is on the crease: pieces grow through
    // the data off it only, and a crease datum joins the piece of its nearest neighbour off it.
    let crease: Vec<bool> = (0..data.len())
        .map(|i| neighbours[i].iter().any(|&j| !linked(data, &normals, i, j)))
        .collect();
    let mut piece_of = vec![usize::MAX; data.len()];
    let mut pieces: Vec<Vec<usize>> = Vec::new();
    for seed in (0..data.len()).filter(|&i| !crease[i]) {
        if piece_of[seed] != usize::MAX {
            continue;
        }
        let id = pieces.len();
        piece_of[seed] = id;
        let mut piece = vec![seed];
        let mut at = 0;
        while at < piece.len() {
            let i = piece[at];
            at += 1;
            for &j in &neighbours[i] {
                if piece_of[j] == usize::MAX && !crease[j] {
                    piece_of[j] = id;
                    piece.push(j);
                }
            }
        }
        pieces.push(piece);
    }
    for i in (0..data.len()).filter(|&i| crease[i]) {
        let off = neighbours[i]
            .iter()
            .find(|&&j| !crease[j])
            .map(|&j| piece_of[j]);
        match off {
            Some(id) => pieces[id].push(i),
            None => pieces.push(vec![i]),
        }
    }
    pieces.sort_by_key(|p| std::cmp::Reverse(p.len()));
    pieces
}

/// Whether neighbours `i` and `j` are linked (module docs, step 2).
fn linked(data: &[Vec3], normals: &[Vec3], i: usize, j: usize) -> bool {
    let d = data[i] - data[j];
    let len = d.norm();
    if len == 0.0 {
        return true;
    }
    (normals[i] - normals[j]).dot(&(d / len)) >= -CREASE
}

/// Unit normals, one per datum, oriented consistently (module docs, step 1).
fn oriented_normals(data: &[Vec3], neighbours: &[Vec<usize>]) -> Vec<Vec3> {
    let mut normals: Vec<Vec3> = (0..data.len())
        .map(|i| {
            let pts: Vec<Vec3> = std::iter::once(data[i])
                .chain(neighbours[i].iter().map(|&j| data[j]))
                .collect();
            let e = crate::fit::init::covariance(&pts).symmetric_eigen();
            let k = e.eigenvalues.imin();
            e.eigenvectors.column(k).into_owned()
        })
        .collect();
    // Prim's walk: the datum reached by the smallest turn next, flipped to agree with the
    // datum it was reached from.
    #[derive(PartialEq)]
    struct Step(f64, usize, usize);
    impl Eq for Step {}
    impl Ord for Step {
        fn cmp(&self, o: &Self) -> Ordering {
            o.0.total_cmp(&self.0)
        }
    }
    impl PartialOrd for Step {
        fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
            Some(self.cmp(o))
        }
    }
    let mut done = vec![false; data.len()];
    let mut heap = BinaryHeap::new();
    for start in 0..data.len() {
        if done[start] {
            continue;
        }
        done[start] = true;
        heap.extend(neighbours[start].iter().map(|&j| Step(0.0, start, j)));
        while let Some(Step(_, from, to)) = heap.pop() {
            if done[to] {
                continue;
            }
            done[to] = true;
            if normals[to].dot(&normals[from]) < 0.0 {
                normals[to] = -normals[to];
            }
            for &j in &neighbours[to] {
                if !done[j] {
                    let turn = 1.0 - normals[to].dot(&normals[j]).abs();
                    heap.push(Step(turn, to, j));
                }
            }
        }
    }
    let centroid = data.iter().sum::<Vec3>() / data.len().max(1) as f64;
    let outward = data
        .iter()
        .zip(&normals)
        .filter(|(p, n)| n.dot(&(*p - centroid)) > 0.0)
        .count();
    if 2 * outward < data.len() {
        for n in &mut normals {
            *n = -*n;
        }
    }
    normals
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::object::synth::{object_by_name, sample_union_surface};

    fn piece_sizes(name: &str, sigma: f64) -> Vec<usize> {
        let o = object_by_name(name).unwrap();
        let data = sample_union_surface(&o, 2000, sigma, 1).unwrap();
        let pieces = convex_pieces(&data, &PointIndex::new(&data));
        assert_eq!(pieces.iter().map(Vec::len).sum::<usize>(), data.len());
        pieces.iter().map(Vec::len).filter(|&n| n >= 100).collect()
    }

    #[test]
    fn a_convex_shape_is_one_piece() {
        for name in ["sphere", "box", "cylinder"] {
            let m = crate::gallery::by_name(name).unwrap();
            let data =
                sample_union_surface(&crate::object::Object::new(vec![m]), 2000, 0.005, 3).unwrap();
            let pieces = convex_pieces(&data, &PointIndex::new(&data));
            assert!(
                pieces[0].len() >= 1900,
                "{name}: {:?}",
                &pieces[..pieces.len().min(4)]
            );
        }
    }

    #[test]
    fn objects_split_at_their_creases() {
        // Each part's share of the union's area, so of the samples (within a tenth of it).
        for sigma in [0.0, 0.005] {
            let snowman = piece_sizes("snowman", sigma);
            assert_eq!(snowman.len(), 3, "snowman σ {sigma}: {snowman:?}");
            let cup = piece_sizes("cup", sigma);
            assert_eq!(cup.len(), 2, "cup σ {sigma}: {cup:?}");
            assert!((150..=300).contains(&cup[1]), "the handle: {cup:?}");
        }
    }
}
