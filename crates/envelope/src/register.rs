//! A level's registration (`docs/method.md`, section 2, eq. 5): the candidates of the windows
//! that meet the middle thirds of the previous level's gaps, tested without data-dependent
//! branches, with the merged peak list and its closed-form envelope sum written in the same
//! walk.

use crate::PeakRule;
use crate::decompose::Pyramid;

/// The merged peak list of one level and the sum over all samples of its envelope.
pub(crate) struct Registered {
    /// Length of the merged list.
    pub(crate) len: usize,
    /// Sum over all `R` samples of the envelope through the merged list, summed gap by gap
    /// in the reference's order.
    pub(crate) sum: f64,
}

/// Registration at the level `n` with windows of `2^k` samples (`k >= 1`) against the
/// previous level's peaks `prev`. A candidate `c` in the gap `(a, b)` is registered when
/// `3(c-a) >= b-a` and `3(c-a) <= 2(b-a)`, i.e. when `c - a` lies in `[ceil(d/3), floor(2d/3)]`
/// with `d = b - a`. Only the windows meeting that interval are looked at: the first and the
/// last of them hold a candidate that may fall outside it, and every window strictly between
/// them lies inside it. Before the first peak `a = 0` and after the last `b = R - 1`, as in
/// the reference.
pub(crate) struct Registration<'a> {
    pub(crate) z: &'a [f64],
    pub(crate) pyramid: &'a Pyramid,
    /// Windows of `2^k` samples.
    pub(crate) k: usize,
    pub(crate) rule: PeakRule,
}

impl Registration<'_> {
    /// Registers level `n` against `prev`, marks the new peaks in `registered_at` and, when
    /// `out` is given, writes the merged list to its front (`out` must hold at least
    /// [`Self::bound`] entries).
    pub(crate) fn register(
        &self,
        prev: &[u32],
        out: Option<&mut [u32]>,
        registered_at: &mut [u8],
        n: u8,
    ) -> Registered {
        match (self.rule, out) {
            (PeakRule::MiddleThird, Some(out)) => {
                self.walk::<false, true>(prev, out, registered_at, n)
            }
            (PeakRule::MiddleThird, None) => {
                self.walk::<false, false>(prev, &mut [], registered_at, n)
            }
            (PeakRule::Ordered, Some(out)) => self.walk::<true, true>(prev, out, registered_at, n),
            (PeakRule::Ordered, None) => self.walk::<true, false>(prev, &mut [], registered_at, n),
        }
    }

    /// Entries the merged list may need, plus the one slot written past its end: the previous
    /// peaks and at most one candidate a window.
    pub(crate) fn bound(&self, prev_len: usize) -> usize {
        let windows = self.z.len().div_ceil(1 << self.k);
        (prev_len + windows).min(self.z.len()) + 1
    }

    fn walk<const ORDERED: bool, const STORE: bool>(
        &self,
        prev: &[u32],
        out: &mut [u32],
        registered_at: &mut [u8],
        n: u8,
    ) -> Registered {
        let z = self.z;
        let r_len = z.len();
        let first = prev[0] as usize;
        let last = prev[prev.len() - 1] as usize;

        // The gap before the first peak (flat envelope z[first] there) starts the list.
        let mut head: Vec<(usize, f64)> = Vec::new();
        self.edge_gap::<ORDERED>(0, first, z[first], &mut head);
        head.push((first, z[first]));
        let (e0, z0) = head[0];
        let mut e = Emitter::<STORE> {
            out,
            len: 0,
            sum: z0 * e0 as f64,
            last: e0,
            z_last: z0,
        };
        if STORE {
            e.out[0] = e0 as u32;
        }
        e.len = 1;
        for &(c, zc) in &head[1..] {
            e.push(c, zc, true);
        }
        for &(c, _) in &head[..head.len() - 1] {
            registered_at[c] = n;
        }

        let k = self.k;
        let mut a = first;
        let mut za = z[first];
        for &b in &prev[1..] {
            let b = b as usize;
            let zb = z[b];
            let d = b - a;
            let lo = a + (d + 2) / 3;
            let hi = a + 2 * d / 3;
            let (m0, m1) = (lo >> k, hi >> k);
            // below the chord a-b (the previous envelope) when the rule asks for it
            let below = |c: usize, zc: f64| {
                !ORDERED || zc <= za + (zb - za) * (c as f64 - a as f64) / (b as f64 - a as f64)
            };
            let (c0, v0) = self.pyramid.argmax_value(z, k, m0);
            let ok0 = (c0 >= lo) & (c0 <= hi) & below(c0, v0);
            mark(registered_at, c0, ok0, n);
            e.push(c0, v0, ok0);
            if m1 > m0 + 1 {
                for m in m0 + 1..m1 {
                    let (c, v) = self.pyramid.argmax_value(z, k, m);
                    let ok = below(c, v);
                    mark(registered_at, c, ok, n);
                    e.push(c, v, ok);
                }
            }
            let (c1, v1) = self.pyramid.argmax_value(z, k, m1);
            let ok1 = (m1 > m0) & (c1 <= hi) & below(c1, v1);
            mark(registered_at, c1, ok1, n);
            e.push(c1, v1, ok1);
            e.push(b, zb, true);
            a = b;
            za = zb;
        }

        // The gap after the last peak (flat envelope z[last] there) ends it.
        let mut tail: Vec<(usize, f64)> = Vec::new();
        self.edge_gap::<ORDERED>(last, r_len - 1, z[last], &mut tail);
        for &(c, zc) in &tail {
            registered_at[c] = n;
            e.push(c, zc, true);
        }
        Registered {
            len: e.len,
            sum: e.sum + e.z_last * (r_len - e.last) as f64,
        }
    }

    /// The candidates registered in the gap before the first peak or after the last, where the
    /// previous envelope is flat at `w_prev`.
    fn edge_gap<const ORDERED: bool>(
        &self,
        a: usize,
        b: usize,
        w_prev: f64,
        found: &mut Vec<(usize, f64)>,
    ) {
        let d = b.saturating_sub(a);
        if d < 2 {
            return;
        }
        let lo = a + d.div_ceil(3);
        let hi = a + 2 * d / 3;
        for m in (lo >> self.k)..=(hi >> self.k) {
            let (c, zc) = self.pyramid.argmax_value(self.z, self.k, m);
            if c >= lo && c <= hi && (!ORDERED || zc <= w_prev) {
                found.push((c, zc));
            }
        }
    }
}

/// Marks `c` as registered at level `n` when `ok`, without a branch.
#[inline(always)]
fn mark(registered_at: &mut [u8], c: usize, ok: bool, n: u8) {
    let slot = &mut registered_at[c];
    *slot = if ok { n } else { *slot };
}

/// Appends to the merged list and to its envelope sum: every candidate is written to the slot
/// past the end and kept (the length advanced, the gap's closed-form term added) only when
/// registered. Adding `-0.0` leaves every float unchanged, so the sum is bit for bit the one
/// over the kept entries alone.
struct Emitter<'o, const STORE: bool> {
    out: &'o mut [u32],
    len: usize,
    sum: f64,
    /// The last kept entry and its height.
    last: usize,
    z_last: f64,
}

impl<const STORE: bool> Emitter<'_, STORE> {
    #[inline(always)]
    fn push(&mut self, c: usize, zc: f64, ok: bool) {
        if STORE {
            self.out[self.len] = c as u32;
        }
        // exact in f64 (indices below 2^32), and defined when c is not past `last`
        let g = c as f64 - self.last as f64;
        let za = self.z_last;
        let term = g * za + (zc - za) * (g - 1.0) / 2.0;
        self.sum += if ok { term } else { -0.0 };
        self.last = if ok { c } else { self.last };
        self.z_last = if ok { zc } else { self.z_last };
        self.len += ok as usize;
    }
}
