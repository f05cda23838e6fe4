//! Dense complex LU factorisation with partial pivoting, in place and allocation-free
//! (Golub & Van Loan, *Matrix Computations*, Alg. 3.4.1), on row-major `n × n` slices.
//!
//! The tracker factors one Jacobian per predictor stage and per Newton iteration; sizes are
//! small (n ≤ 40), so a straightforward right-looking factorisation is the fastest choice.
//! [`Lu`] factors the matrix with its columns taken in a fixed *elimination order*: the
//! sparsest columns first ([`Lu::sparsest_first`]), so that the rows whose multiplier is an
//! exact zero are skipped while the structure lasts (docs/homotopy.md §Column order).

use super::C64;

/// Cheap modulus `|re| + |im|` (within a factor √2 of `|z|`), used for pivoting and norms.
#[inline]
pub(crate) fn abs1(z: C64) -> f64 {
    z.re.abs() + z.im.abs()
}

/// The larger of `a` and `b`, NaN if either is: `f64::max` drops a NaN, so a norm folded with
/// it calls a NaN vector small (until session 19 the corrector accepted NaN iterates as
/// converged, and a path through a region where the system has no value "succeeded" at NaN).
#[inline]
pub(crate) fn max_or_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// The matrix was exactly singular (a zero pivot column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ZeroPivot;

/// Factors `a = P·L·U` in place (`L` unit lower, below the diagonal; `U` on and above it);
/// `piv[k]` is the row swapped with row `k` at step `k`.
pub(crate) fn lu_factor(a: &mut [C64], n: usize, piv: &mut [usize]) -> Result<(), ZeroPivot> {
    debug_assert!(a.len() >= n * n && piv.len() >= n);
    for k in 0..n {
        let (mut p, mut best) = (k, abs1(a[k * n + k]));
        for r in k + 1..n {
            let v = abs1(a[r * n + k]);
            if v > best {
                p = r;
                best = v;
            }
        }
        piv[k] = p;
        if best == 0.0 {
            return Err(ZeroPivot);
        }
        if p != k {
            for c in 0..n {
                a.swap(k * n + c, p * n + c);
            }
        }
        let inv = a[k * n + k].inv();
        for r in k + 1..n {
            let l = a[r * n + k] * inv;
            a[r * n + k] = l;
            if l != C64::new(0.0, 0.0) {
                let (top, bottom) = a.split_at_mut(r * n);
                let pivot_row = &top[k * n + k + 1..k * n + n];
                for (dst, &src) in bottom[k + 1..n].iter_mut().zip(pivot_row) {
                    *dst -= l * src;
                }
            }
        }
    }
    Ok(())
}

/// Solves `A·y = b` in place with the factors of [`lu_factor`].
pub(crate) fn lu_solve(a: &[C64], n: usize, piv: &[usize], b: &mut [C64]) {
    for (k, &pk) in piv[..n].iter().enumerate() {
        b.swap(k, pk);
    }
    for r in 1..n {
        let row = &a[r * n..r * n + r];
        let s: C64 = row.iter().zip(&b[..r]).map(|(&l, &y)| l * y).sum();
        b[r] -= s;
    }
    for r in (0..n).rev() {
        let row = &a[r * n + r + 1..r * n + n];
        let s: C64 = row.iter().zip(&b[r + 1..n]).map(|(&u, &y)| u * y).sum();
        b[r] = (b[r] - s) / a[r * n + r];
    }
}

/// LU factors with partial (row) pivoting of `A·Q`, `Q` the permutation of a fixed column
/// order: `order[c]` is the column of `A` eliminated at step `c`. Any order gives a valid
/// factorisation with the same pivoting rule; the order only decides how many exact zeros
/// the elimination meets. A solve returns `A⁻¹b` in the original column order.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Lu {
    order: Vec<usize>,
    /// Whether `order` is not the natural one (else rows and solutions need no permuting).
    permuted: bool,
    piv: Vec<usize>,
    /// One row (or right-hand side) of scratch for the permutations.
    tmp: Vec<C64>,
}

impl Lu {
    /// Factors of an `n × n` matrix eliminated in the natural column order.
    #[cfg(test)]
    pub fn natural(n: usize) -> Self {
        Lu::with_order((0..n).collect())
    }

    /// Factors eliminating the columns in `order` (a permutation of `0..n`).
    pub fn with_order(order: Vec<usize>) -> Self {
        let n = order.len();
        debug_assert!({
            let mut seen = order.clone();
            seen.sort_unstable();
            seen.iter().copied().eq(0..n)
        });
        Lu {
            permuted: order.iter().enumerate().any(|(c, &o)| c != o),
            order,
            piv: vec![0; n],
            tmp: vec![C64::new(0.0, 0.0); n],
        }
    }

    /// The order that eliminates the columns with fewest non-zeros of `pattern` (row-major
    /// `n × n`, e.g. a Jacobian at a random point, where every structural non-zero is non-zero)
    /// first, ties in natural order. For the depth equations these are the depths of the views
    /// other than the first (each in the few equations of one view pair), then the first
    /// view's depths, then the intrinsics, which every equation touches: eliminating a depth
    /// only changes the rows of its view pair, so the others are skipped. A dense matrix keeps
    /// the natural order.
    pub fn sparsest_first(pattern: &[C64], n: usize) -> Self {
        let count = |c: usize| {
            (0..n)
                .filter(|&r| pattern[r * n + c] != C64::new(0.0, 0.0))
                .count()
        };
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&c| count(c));
        Lu::with_order(order)
    }

    /// The elimination order (`order[c]` = column eliminated at step `c`).
    #[cfg(test)]
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// Size of the matrix.
    pub fn n(&self) -> usize {
        self.order.len()
    }

    /// Factors `a` (row-major `n × n`) in place: its columns are permuted into the elimination
    /// order, then [`lu_factor`]ed.
    pub fn factor(&mut self, a: &mut [C64]) -> Result<(), ZeroPivot> {
        let n = self.n();
        if self.permuted {
            for row in a[..n * n].chunks_exact_mut(n) {
                for (t, &o) in self.tmp.iter_mut().zip(&self.order) {
                    *t = row[o];
                }
                row.copy_from_slice(&self.tmp);
            }
        }
        lu_factor(a, n, &mut self.piv)
    }

    /// Solves `A·y = b` in place with the factors [`factor`](Self::factor) left in `a`.
    pub fn solve(&mut self, a: &[C64], b: &mut [C64]) {
        let n = self.n();
        lu_solve(a, n, &self.piv, b);
        if self.permuted {
            for (&z, &o) in b[..n].iter().zip(&self.order) {
                self.tmp[o] = z;
            }
            b[..n].copy_from_slice(&self.tmp);
        }
    }
}

/// `‖A‖_∞` in the `abs1` modulus (maximum absolute row sum).
pub(crate) fn norm_inf(a: &[C64], n: usize) -> f64 {
    (0..n)
        .map(|r| a[r * n..(r + 1) * n].iter().map(|&z| abs1(z)).sum::<f64>())
        .fold(0.0, max_or_nan)
}

/// `‖A⁻¹‖_∞` from the factors, by solving for every unit vector: O(n³), done once per path end.
/// `col` and `rowsum` are length-`n` scratch vectors.
pub(crate) fn inverse_norm_inf(a: &[C64], lu: &mut Lu, col: &mut [C64], rowsum: &mut [f64]) -> f64 {
    let n = lu.n();
    rowsum[..n].fill(0.0);
    for j in 0..n {
        col[..n].fill(C64::new(0.0, 0.0));
        col[j] = C64::new(1.0, 0.0);
        lu.solve(a, col);
        for (s, &z) in rowsum[..n].iter_mut().zip(col.iter()) {
            *s += abs1(z);
        }
    }
    rowsum[..n].iter().copied().fold(0.0, max_or_nan)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn random_matrix(n: usize, rng: &mut impl Rng) -> Vec<C64> {
        (0..n * n)
            .map(|_| C64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
            .collect()
    }

    #[test]
    fn solve_matches_matrix_vector_product() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for n in [1, 2, 5, 18, 33] {
            let a = random_matrix(n, &mut rng);
            let y: Vec<C64> = (0..n).map(|i| C64::new(i as f64, 1.0 - i as f64)).collect();
            let mut b: Vec<C64> = (0..n)
                .map(|r| (0..n).map(|c| a[r * n + c] * y[c]).sum())
                .collect();
            let mut lu = a.clone();
            let mut piv = vec![0; n];
            lu_factor(&mut lu, n, &mut piv).unwrap();
            lu_solve(&lu, n, &piv, &mut b);
            for (u, v) in b.iter().zip(&y) {
                assert!((u - v).norm() < 1e-9 * (1.0 + v.norm()), "n={n}");
            }
        }
    }

    /// A block-arrow matrix like the depth equations' Jacobian: two diagonal blocks of sparse
    /// columns, then dense columns.
    fn arrow_matrix(rng: &mut impl Rng) -> (Vec<C64>, usize) {
        let n = 10;
        let mut a = vec![C64::new(0.0, 0.0); n * n];
        for r in 0..n {
            // Each block column gets at least one non-zero, so the matrix is nonsingular.
            let block = if r < 5 { 0..3 } else { 3..6 };
            let diagonal = block.start + r % 3;
            for c in block.chain(6..n) {
                if c >= 6 || rng.gen_bool(0.7) || c == diagonal {
                    a[r * n + c] = C64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
                }
            }
        }
        (a, n)
    }

    #[test]
    fn a_column_order_solves_the_same_system() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for trial in 0..50 {
            let (a, n) = if trial % 2 == 0 {
                arrow_matrix(&mut rng)
            } else {
                (random_matrix(7, &mut rng), 7)
            };
            let y: Vec<C64> = (0..n).map(|i| C64::new(1.0 + i as f64, -0.5)).collect();
            let b: Vec<C64> = (0..n)
                .map(|r| (0..n).map(|c| a[r * n + c] * y[c]).sum())
                .collect();
            let mut lu = Lu::sparsest_first(&a, n);
            let (mut f, mut x) = (a.clone(), b.clone());
            lu.factor(&mut f).unwrap();
            lu.solve(&f, &mut x);
            for (u, v) in x.iter().zip(&y) {
                assert!((u - v).norm() < 1e-9 * (1.0 + v.norm()), "trial {trial}");
            }
        }
        // The sparse columns of the arrow come first, the dense ones last, and a dense matrix
        // keeps its natural order.
        let (a, n) = arrow_matrix(&mut rng);
        let order = Lu::sparsest_first(&a, n).order;
        assert!(order[..6].iter().all(|&c| c < 6) && order[6..].iter().all(|&c| c >= 6));
        let dense = random_matrix(5, &mut rng);
        assert_eq!(Lu::sparsest_first(&dense, 5), Lu::natural(5));
    }

    #[test]
    fn condition_of_a_diagonal_matrix_is_exact() {
        let n = 4;
        let mut a = vec![C64::new(0.0, 0.0); n * n];
        for (i, d) in [1.0, 1e-3, 10.0, 2.0].iter().enumerate() {
            a[i * n + i] = C64::new(*d, 0.0);
        }
        let na = norm_inf(&a, n);
        let mut lu = Lu::with_order(vec![2, 0, 3, 1]);
        lu.factor(&mut a).unwrap();
        let (mut col, mut rs) = (vec![C64::new(0.0, 0.0); n], vec![0.0; n]);
        let ninv = inverse_norm_inf(&a, &mut lu, &mut col, &mut rs);
        assert!((na * ninv - 1e4).abs() < 1e-8);
        let mut z = vec![C64::new(0.0, 0.0); 4];
        let mut piv = vec![0; 2];
        assert_eq!(lu_factor(&mut z, 2, &mut piv), Err(ZeroPivot));
    }
}
