//! The batched route: a rule's points in structure-of-arrays batches of [`BATCH`], for
//! integrands that evaluate many points at once (vectorised densities), compiled at the
//! SIMD level chosen at run time ([`crate::simd`]).
//!
//! Batches run on across the fan's triangles (no idle lanes for rules with fewer than 16
//! points per triangle); the adaptive rule's triangles start batches of their own. Two
//! ways to hand them over, with the same batches in the same order:
//! - [`integrate_batched`]: one batch per call of the integrand;
//! - [`integrate_chunked`]: up to [`CHUNK`] batches per call, for integrands whose
//!   evaluation is a dynamic call that dispatches by itself (a `dyn` density): one call,
//!   one dispatch, for a whole default-rule cell.

use crate::QuadratureError;
use crate::evaluator::{Integrand, TriangleEvaluator};
use crate::report::Report;
use crate::rules::{Rule, mapped, run};
use crate::simd::{self, Simd, WithSimd};
use crate::triangle_tables::TriangleRule;
use ladybug_geometry::{Point, PolygonView};

/// Most quadrature points in one [`PointBatch`].
pub const BATCH: usize = 16;

/// Most batches in one call of a chunked integrand ([`integrate_chunked`]): 128 points,
/// a whole cell of the default rule (degree 8, 16 points per fan triangle) with up to
/// ten vertices.
pub const CHUNK: usize = 8;

/// Up to [`BATCH`] quadrature points of one cell in structure-of-arrays form, for
/// integrands that evaluate many points at once (vectorised exponentials).
///
/// Lanes `len..BATCH` are padding: a point of the cell with weight exactly 0, so an
/// integrand may compute all [`BATCH`] lanes unconditionally (its values there are finite
/// and contribute `0 · f = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointBatch {
    /// Number of real points.
    pub len: usize,
    /// x coordinates.
    pub x: [f64; BATCH],
    /// y coordinates.
    pub y: [f64; BATCH],
    /// Weights (area × rule weight; 0 in the padding).
    pub w: [f64; BATCH],
    /// The cell's bounding box `(lower left, upper right)`: every point lies in it, so a
    /// density may skip terms that are negligible on the whole box.
    pub bounds: (Point, Point),
}

impl PointBatch {
    #[inline(always)]
    fn empty(bounds: (Point, Point)) -> Self {
        Self {
            len: 0,
            x: [0.0; BATCH],
            y: [0.0; BATCH],
            w: [0.0; BATCH],
            bounds,
        }
    }

    /// Fill lanes `len..` with the padding point `at`, weight 0.
    #[inline(always)]
    fn pad(&mut self, at: Point) {
        for k in self.len..BATCH {
            self.x[k] = at.x;
            self.y[k] = at.y;
            self.w[k] = 0.0;
        }
    }

    /// Append a point (the batch must not be full).
    #[inline(always)]
    fn push(&mut self, q: Point, w: f64) {
        let l = self.len;
        self.x[l] = q.x;
        self.y[l] = q.y;
        self.w[l] = w;
        self.len += 1;
    }

    /// Point k.
    #[inline(always)]
    pub fn point(&self, k: usize) -> Point {
        Point::new(self.x[k], self.y[k])
    }
}

/// `Σ_k a[k] b[k]` over a batch, in a fixed order (four interleaved partial sums, then
/// `(s0 + s1) + (s2 + s3)`), which the compiler vectorises; the same bits on every call
/// and at every SIMD level.
#[inline(always)]
pub fn batch_dot(a: &[f64; BATCH], b: &[f64; BATCH]) -> f64 {
    let mut s = [0.0; 4];
    for (ca, cb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for l in 0..4 {
            s[l] += ca[l] * cb[l];
        }
    }
    // The four partial sums are one 4-lane vector (AVX2/AVX-512: a ymm register).
    // `black_box` keeps the optimiser from fusing the final pairwise sums into the
    // loop: left alone, LLVM's SLP vectoriser regroups the lanes as {s0, s2}, {s1, s3}
    // and spends some 30 shuffles per dot (measured in the disassembly at every level);
    // with the vector stored and the three sums done on it, a dot is 18 instructions.
    // The value is unchanged (same operations, same order).
    let s = std::hint::black_box(s);
    (s[0] + s[1]) + (s[2] + s[3])
}

/// Integrate over a convex cell with the points handed to the integrand in batches:
/// `f(batch, out)` must add `Σ_k batch.w[k] f(q_k)` to `out`. Same rules, points, weights
/// and errors as [`crate::integrate`]; per batch the points are in the same order as there.
/// Dispatched once ([`simd::dispatch`]): the whole integration, `f` included where it is
/// inlined, runs at the active SIMD level.
///
/// For [`Rule::Adaptive`] the `∫|f|` of the relative tolerance is accumulated per batch
/// (`Σ |Σ_batch w f|`, a lower bound of `∫|f|`), so the tolerance is, if anything,
/// stricter than with [`crate::integrate`]; components that do not change sign are
/// unaffected.
///
/// # Errors
/// As [`crate::integrate`].
///
/// # Example
/// ```
/// use ladybug_geometry::ConvexPolygon;
/// use ladybug_quadrature::{PointBatch, Rule, integrate_batched};
/// let q = ConvexPolygon::unit_square();
/// let mut out = [0.0; 2];
/// integrate_batched(q.view(), &Rule::default(), &mut out, |b: &PointBatch, acc: &mut [f64]| {
///     for k in 0..b.len {
///         acc[0] += b.w[k];
///         acc[1] += b.w[k] * b.x[k] * b.x[k];
///     }
/// }).unwrap();
/// assert!((out[0] - 1.0).abs() < 1e-15 && (out[1] - 1.0 / 3.0).abs() < 1e-15);
/// ```
pub fn integrate_batched<F>(
    cell: PolygonView<'_>,
    rule: &Rule,
    out: &mut [f64],
    f: F,
) -> Result<Report, QuadratureError>
where
    F: FnMut(&PointBatch, &mut [f64]),
{
    struct Op<'a, 'c, F> {
        cell: PolygonView<'c>,
        rule: &'a Rule,
        out: &'a mut [f64],
        f: F,
    }
    impl<F: FnMut(&PointBatch, &mut [f64])> WithSimd for Op<'_, '_, F> {
        type Output = Result<Report, QuadratureError>;
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
            integrate_batched_at(simd, self.cell, self.rule, self.out, self.f)
        }
    }
    simd::dispatch(Op { cell, rule, out, f })
}

/// [`integrate_batched`] for a caller that has already dispatched
/// ([`simd::dispatch`]): the whole integration, `f` included, is inlined into the
/// caller and so compiled at its level (`simd` is the caller's token). Same points,
/// weights, order and bits as [`integrate_batched`].
///
/// # Errors
/// As [`crate::integrate`].
#[inline(always)]
pub fn integrate_batched_at<S: Simd, F>(
    simd: S,
    cell: PolygonView<'_>,
    rule: &Rule,
    out: &mut [f64],
    f: F,
) -> Result<Report, QuadratureError>
where
    F: FnMut(&PointBatch, &mut [f64]),
{
    let _ = simd;
    let mut eval = Batched::new(EachBatch {
        f,
        batch: PointBatch::empty((Point::origin(), Point::origin())),
    });
    run(cell, rule, out, &mut eval)
}

/// [`integrate_batched`] with up to [`CHUNK`] batches per call: `f(batches, out)` must
/// add `Σ_b Σ_k b.w[k] f(q_k)` to `out`, batch by batch in order (then the result has
/// the bits of [`integrate_batched`] with the same per-batch work). The adaptive rule
/// hands over one batch at a time (its error estimate needs each triangle's sums).
/// For an integrand whose evaluation is a dynamic call that dispatches by itself
/// ([`simd::dispatch`]), so that it dispatches once per chunk, not once per batch.
///
/// # Errors
/// As [`crate::integrate`].
pub fn integrate_chunked<F>(
    cell: PolygonView<'_>,
    rule: &Rule,
    out: &mut [f64],
    f: F,
) -> Result<Report, QuadratureError>
where
    F: FnMut(&[PointBatch], &mut [f64]),
{
    struct Op<'a, 'c, F> {
        cell: PolygonView<'c>,
        rule: &'a Rule,
        out: &'a mut [f64],
        f: F,
    }
    impl<F: FnMut(&[PointBatch], &mut [f64])> WithSimd for Op<'_, '_, F> {
        type Output = Result<Report, QuadratureError>;
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
            integrate_chunked_at(simd, self.cell, self.rule, self.out, self.f)
        }
    }
    simd::dispatch(Op { cell, rule, out, f })
}

/// [`integrate_chunked`] for a caller that has already dispatched (`simd` is its token).
///
/// # Errors
/// As [`crate::integrate`].
#[inline(always)]
pub fn integrate_chunked_at<S: Simd, F>(
    simd: S,
    cell: PolygonView<'_>,
    rule: &Rule,
    out: &mut [f64],
    f: F,
) -> Result<Report, QuadratureError>
where
    F: FnMut(&[PointBatch], &mut [f64]),
{
    let _ = simd;
    // This thread's buffer ([`take_chunk_buffer`], emptied: the integration stays in
    // this function, compiled at the caller's SIMD level), put back after.
    let mut buf = take_chunk_buffer();
    let r = run(cell, rule, out, &mut chunks(f, &mut buf));
    CHUNK_BUFFER.with(|c| c.set(Some(buf)));
    r
}

/// Where the batched route builds its batches and what it does with a full one.
trait Sink {
    /// The batch being filled.
    fn current(&mut self) -> &mut PointBatch;
    /// The current batch is complete (full, or padded): hand it over now or later.
    fn commit(&mut self, out: &mut [f64]);
    /// Hand over every committed batch not yet handed over.
    fn flush(&mut self, out: &mut [f64]);
}

/// One batch per call.
struct EachBatch<F> {
    f: F,
    batch: PointBatch,
}

impl<F: FnMut(&PointBatch, &mut [f64])> Sink for EachBatch<F> {
    #[inline(always)]
    fn current(&mut self) -> &mut PointBatch {
        &mut self.batch
    }
    #[inline(always)]
    fn commit(&mut self, out: &mut [f64]) {
        (self.f)(&self.batch, out);
        self.batch.len = 0;
    }
    #[inline(always)]
    fn flush(&mut self, _: &mut [f64]) {}
}

/// Up to [`CHUNK`] batches per call.
struct Chunks<'b, F> {
    f: F,
    buf: &'b mut [PointBatch; CHUNK],
    /// Committed batches in `buf`.
    full: usize,
}

impl<F: FnMut(&[PointBatch], &mut [f64])> Sink for Chunks<'_, F> {
    #[inline(always)]
    fn current(&mut self) -> &mut PointBatch {
        &mut self.buf[self.full]
    }
    #[inline(always)]
    fn commit(&mut self, out: &mut [f64]) {
        self.full += 1;
        if self.full == CHUNK {
            self.flush(out);
        }
    }
    #[inline(always)]
    fn flush(&mut self, out: &mut [f64]) {
        if self.full > 0 {
            (self.f)(&self.buf[..self.full], out);
            for b in &mut self.buf[..self.full] {
                b.len = 0;
            }
            self.full = 0;
        }
    }
}

/// A batched integrand: builds the batches, hands them to its sink.
struct Batched<K> {
    sink: K,
    /// The adaptive route's per-triangle sums and the cell's bounding box.
    scratch: Option<(Vec<f64>, (Point, Point))>,
}

impl<K: Sink> Batched<K> {
    #[inline(always)]
    fn new(sink: K) -> Self {
        Self {
            sink,
            scratch: None,
        }
    }

    /// Append a point to the current batch, committing it when full.
    #[inline(always)]
    fn push(&mut self, q: Point, w: f64, bounds: (Point, Point), out: &mut [f64]) {
        let b = self.sink.current();
        if b.len == 0 {
            b.bounds = bounds;
        }
        b.push(q, w);
        if b.len == BATCH {
            self.sink.commit(out);
        }
    }

    /// Pad a partly filled current batch with `at` and commit it.
    #[inline(always)]
    fn close(&mut self, at: Point, out: &mut [f64]) {
        let b = self.sink.current();
        if b.len > 0 {
            b.pad(at);
            self.sink.commit(out);
        }
    }

    /// Append the points of `t` on triangle `tri` to the batches (committing full ones),
    /// a run of lanes at a time: the rest of the current batch, then whole batches, then
    /// the start of the next. Each run is one loop over lanes, which vectorises whatever
    /// lane the batch is at. (Point by point, as the rules of 19 or 25 points per
    /// triangle went whenever a batch was part full, they took some 30 instructions each:
    /// a tenth of `rule_cost 1000 5 auto`'s, by callgrind.) The same points (`mapped`),
    /// weights and order as point by point, so the same bits.
    #[inline(always)]
    fn append_triangle(
        &mut self,
        t: &TriangleRule,
        tri: [Point; 3],
        bounds: (Point, Point),
        out: &mut [f64],
    ) {
        let (a, e1, e2) = (tri[0], tri[1] - tri[0], tri[2] - tri[0]);
        let area = 0.5 * (e1.x * e2.y - e1.y * e2.x);
        let (mut pts, mut ws) = (t.points, t.weights);
        while !pts.is_empty() {
            let b = self.sink.current();
            if b.len == 0 {
                b.bounds = bounds;
            }
            let start = b.len;
            let m = (BATCH - start).min(pts.len());
            let lanes = b.x[start..start + m]
                .iter_mut()
                .zip(&mut b.y[start..start + m])
                .zip(&mut b.w[start..start + m]);
            for (((x, y), w), (p, pw)) in lanes.zip(pts[..m].iter().zip(&ws[..m])) {
                let q = mapped(a, e1, e2, p[0], p[1]);
                *x = q.x;
                *y = q.y;
                *w = area * pw;
            }
            b.len = start + m;
            (pts, ws) = (&pts[m..], &ws[m..]);
            if b.len == BATCH {
                self.sink.commit(out);
            }
        }
    }

    /// The points of `t` on triangle `tri` in batches of their own.
    #[inline(always)]
    fn triangle_points(
        &mut self,
        t: &TriangleRule,
        tri: [Point; 3],
        bounds: (Point, Point),
        out: &mut [f64],
    ) {
        self.append_triangle(t, tri, bounds, out);
        self.close(tri[0], out);
    }

    #[inline(always)]
    fn bounds_or(&self, tri: [Point; 3]) -> (Point, Point) {
        self.scratch.as_ref().map_or((tri[0], tri[0]), |s| s.1)
    }
}

impl<K: Sink> TriangleEvaluator for Batched<K> {
    /// Each batch's sums are taken on their own (`∫|f|` is accumulated per batch).
    #[inline(always)]
    fn with_abs(&mut self, t: &TriangleRule, tri: [Point; 3], acc: &mut [f64], abs: &mut [f64]) {
        let bounds = self.bounds_or(tri);
        let (mut scratch, _) = self.scratch.take().unwrap_or_else(|| (Vec::new(), bounds));
        // (`set_bounds` may have created the scratch before its size was known.)
        scratch.resize(acc.len(), 0.0);
        let (a, e1, e2) = (tri[0], tri[1] - tri[0], tri[2] - tri[0]);
        let area = 0.5 * (e1.x * e2.y - e1.y * e2.x);
        let mut add = |sink: &mut K, scratch: &mut Vec<f64>| {
            scratch.fill(0.0);
            sink.commit(scratch);
            sink.flush(scratch);
            for ((s, a), m) in scratch.iter().zip(acc.iter_mut()).zip(abs.iter_mut()) {
                *a += s;
                *m += s.abs();
            }
        };
        for (&[xi, eta], &w) in t.points.iter().zip(t.weights) {
            let b = self.sink.current();
            if b.len == 0 {
                b.bounds = bounds;
            }
            b.push(mapped(a, e1, e2, xi, eta), area * w);
            if b.len == BATCH {
                add(&mut self.sink, &mut scratch);
            }
        }
        let b = self.sink.current();
        if b.len > 0 {
            b.pad(a);
            add(&mut self.sink, &mut scratch);
        }
        self.scratch = Some((scratch, bounds));
    }

    #[inline(always)]
    fn plain(&mut self, t: &TriangleRule, tri: [Point; 3], acc: &mut [f64]) {
        let bounds = self.bounds_or(tri);
        self.triangle_points(t, tri, bounds, acc);
        self.sink.flush(acc);
    }
}

impl<K: Sink> Integrand for Batched<K> {
    #[inline(always)]
    fn triangle(
        &mut self,
        t: &TriangleRule,
        tri: [Point; 3],
        bounds: (Point, Point),
        out: &mut [f64],
    ) {
        self.triangle_points(t, tri, bounds, out);
    }

    /// The fan's points in the same order as triangle by triangle, but batches run on
    /// across triangles, so that rules with fewer than 16 points per triangle do not
    /// leave lanes idle (degree 4: 6 points, 10 lanes of padding per triangle otherwise).
    #[inline(always)]
    fn fan(&mut self, t: &TriangleRule, v: &[Point], bounds: (Point, Point), out: &mut [f64]) {
        for k in 1..v.len() - 1 {
            self.append_triangle(t, [v[0], v[k], v[k + 1]], bounds, out);
        }
        self.close(v[0], out);
    }

    #[inline(always)]
    fn points(
        &mut self,
        pts: &mut dyn Iterator<Item = (Point, f64)>,
        bounds: (Point, Point),
        out: &mut [f64],
    ) {
        let mut pad = None;
        for (q, w) in pts {
            pad.get_or_insert(q);
            self.push(q, w, bounds, out);
        }
        if let Some(at) = pad {
            self.close(at, out);
        }
    }

    #[inline(always)]
    fn set_bounds(&mut self, bounds: (Point, Point)) {
        match &mut self.scratch {
            Some(s) => s.1 = bounds,
            None => self.scratch = Some((Vec::new(), bounds)),
        }
    }

    #[inline(always)]
    fn finish(&mut self, out: &mut [f64]) {
        self.sink.flush(out);
    }
}

thread_local! {
    /// Each thread's chunk of batches for [`integrate_chunked_at`], reused from cell to
    /// cell: a fresh one per cell was 3.4 KB to zero each time, 2–4% of a 1000-robot
    /// `ladybug run` step (`perf record`). Nothing in it is read before it is written (a
    /// batch's lanes are filled or padded, and its bounds set, before it is handed over).
    /// (Borrowed in a closure instead, `LocalKey::with`, the integration ran inside that
    /// closure, outside the dispatched function, at the baseline SIMD level: the 1000-robot
    /// step 15% slower on one thread.)
    static CHUNK_BUFFER: std::cell::Cell<Option<Box<[PointBatch; CHUNK]>>> =
        const { std::cell::Cell::new(None) };
}

/// This thread's [`CHUNK_BUFFER`], taken out (a pointer's move) and emptied, or a fresh
/// one on the thread's first call and inside a chunked integrand (the outer call holds
/// it). No integration leaves a batch filled today (every error is raised before a point
/// is added or after the batches are handed over); emptied so that one added later cannot
/// leak into the next cell.
#[inline(always)]
fn take_chunk_buffer() -> Box<[PointBatch; CHUNK]> {
    let mut buf = CHUNK_BUFFER.with(std::cell::Cell::take).unwrap_or_else(|| {
        Box::new([PointBatch::empty((Point::origin(), Point::origin())); CHUNK])
    });
    for b in buf.iter_mut() {
        b.len = 0;
    }
    buf
}

/// The chunked route's integrand: `f` fed from `buf`'s batches (emptied by
/// [`take_chunk_buffer`]).
#[inline(always)]
fn chunks<F>(f: F, buf: &mut [PointBatch; CHUNK]) -> Batched<Chunks<'_, F>>
where
    F: FnMut(&[PointBatch], &mut [f64]),
{
    Batched::new(Chunks { f, buf, full: 0 })
}
