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
            k: self.k,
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

        // The gaps between peaks: windows wholly inside the profile for every `b` with
        // `b + 2^k <= R` (the windows met lie before `hi + 2^k`), so the fine levels take
        // their candidates by a fixed tournament there.
        let k = self.k;
        let bs = &prev[1..];
        let safe = bs.partition_point(|&b| b as usize + (1 << k) <= r_len);
        let state = (first, z[first]);
        let general = |m: usize| self.pyramid.argmax_value(z, k, m);
        let state = match k {
            1 => inside::<ORDERED, STORE, _>(
                &bs[..safe],
                state,
                |m| fixed::<2>(z, m),
                &mut e,
                registered_at,
                n,
                z,
            ),
            2 => inside::<ORDERED, STORE, _>(
                &bs[..safe],
                state,
                |m| fixed::<4>(z, m),
                &mut e,
                registered_at,
                n,
                z,
            ),
            3 => inside::<ORDERED, STORE, _>(
                &bs[..safe],
                state,
                |m| fixed::<8>(z, m),
                &mut e,
                registered_at,
                n,
                z,
            ),
            _ => inside::<ORDERED, STORE, _>(
                &bs[..safe],
                state,
                |m| self.pyramid.argmax_whole(z, k, m),
                &mut e,
                registered_at,
                n,
                z,
            ),
        };
        inside::<ORDERED, STORE, _>(&bs[safe..], state, general, &mut e, registered_at, n, z);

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

/// The gaps from the peak `a` (height `za`) to each of `bs` in turn, the candidate of window
/// `m` given by `argmax`; returns the last peak and its height.
#[inline(always)]
fn inside<const ORDERED: bool, const STORE: bool, F: Fn(usize) -> (usize, f64)>(
    bs: &[u32],
    (mut a, mut za): (usize, f64),
    argmax: F,
    e: &mut Emitter<'_, STORE>,
    registered_at: &mut [u8],
    n: u8,
    z: &[f64],
) -> (usize, f64) {
    for &b in bs {
        let b = b as usize;
        let zb = z[b];
        let d = b - a;
        let lo = a + d.div_ceil(3);
        let hi = a + 2 * d / 3;
        let (m0, m1) = (e.window(lo), e.window(hi));
        // below the chord a-b (the previous envelope) when the rule asks for it
        let below = |c: usize, zc: f64| {
            !ORDERED || zc <= za + (zb - za) * (c as f64 - a as f64) / (b as f64 - a as f64)
        };
        let (c0, v0) = argmax(m0);
        let ok0 = (c0 >= lo) & (c0 <= hi) & below(c0, v0);
        mark(registered_at, c0, ok0, n);
        e.push(c0, v0, ok0);
        if m1 > m0 + 1 {
            for m in m0 + 1..m1 {
                let (c, v) = argmax(m);
                let ok = below(c, v);
                mark(registered_at, c, ok, n);
                e.push(c, v, ok);
            }
        }
        let (c1, v1) = argmax(m1);
        let ok1 = (m1 > m0) & (c1 <= hi) & below(c1, v1);
        mark(registered_at, c1, ok1, n);
        e.push(c1, v1, ok1);
        e.push_kept(b, zb);
        a = b;
        za = zb;
    }
    (a, za)
}

/// The highest sample of window `m` of `W` samples (wholly inside `z`) and its height.
#[inline(always)]
fn fixed<const W: usize>(z: &[f64], m: usize) -> (usize, f64) {
    let start = m * W;
    let w: &[f64; W] = z[start..start + W].try_into().expect("W samples");
    let (pos, v) = crate::decompose::tournament::<W>(w);
    (start + pos, v)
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
    /// Windows of `2^k` samples.
    k: usize,
    len: usize,
    sum: f64,
    /// The last kept entry and its height.
    last: usize,
    z_last: f64,
}

impl<const STORE: bool> Emitter<'_, STORE> {
    /// Window of `2^k` samples holding sample `r`.
    #[inline(always)]
    fn window(&self, r: usize) -> usize {
        r >> self.k
    }

    /// Appends an entry that is always kept (a previous level's peak).
    #[inline(always)]
    fn push_kept(&mut self, c: usize, zc: f64) {
        if STORE {
            self.out[self.len] = c as u32;
        }
        let g = (c - self.last) as f64;
        let za = self.z_last;
        self.sum += g * za + (zc - za) * (g - 1.0) / 2.0;
        self.last = c;
        self.z_last = zc;
        self.len += 1;
    }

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
