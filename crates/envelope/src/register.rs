//! A level's registration (`docs/method.md`, section 2, eq. 5): the candidates of the windows
//! that meet the middle thirds of the previous level's gaps, tested without data-dependent
//! branches, with the merged peak list and its closed-form envelope sum written in the same
//! walk.

use crate::PeakRule;
use crate::decompose::Stats;

/// Registration at the level `n` with windows of `2^k` samples (`k >= 1`) against the
/// previous level's peaks `prev`. A candidate `c` in the gap `(a, b)` is registered when
/// `3(c-a) >= b-a` and `3(c-a) <= 2(b-a)`, i.e. when `c - a` lies in `[ceil(d/3), floor(2d/3)]`
/// with `d = b - a`. Only the windows meeting that interval are looked at: the first and the
/// last of them hold a candidate that may fall outside it, and every window strictly between
/// them lies inside it. Before the first peak `a = 0` and after the last `b = R - 1`, as in
/// the reference.
pub(crate) struct Registration<'a> {
    pub(crate) z: &'a [f64],
    /// The highest sample of every window of `2^k` samples in the region.
    pub(crate) maxima: LevelMaxima<'a>,
    /// Windows of `2^k` samples.
    pub(crate) k: usize,
    pub(crate) rule: PeakRule,
}

impl Registration<'_> {
    /// Registers level `n` in one region of the profile: `prev` is the previous level's list
    /// there, from a peak kept at every level to the next (or to the profile's end), and the
    /// region's merged list is written to the front of `out` (at least `prev`'s span plus two
    /// entries). `sum` carries the level's envelope sum from the regions before, in the
    /// reference's order: the region that holds the profile's start (`head`) starts it with
    /// the flat part before the first peak, the one that holds its end (`tail`) closes it
    /// with the flat part after the last. Returns the length of the merged list.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn region(
        &self,
        prev: &[u32],
        out: &mut [u32],
        sum: &mut f64,
        registered_at: &mut [u8],
        n: u8,
        head: bool,
        tail: bool,
    ) -> usize {
        match self.rule {
            PeakRule::MiddleThird => {
                self.walk::<false>(prev, out, sum, registered_at, n, head, tail)
            }
            PeakRule::Ordered => self.walk::<true>(prev, out, sum, registered_at, n, head, tail),
        }
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn walk<const ORDERED: bool>(
        &self,
        prev: &[u32],
        out: &mut [u32],
        sum: &mut f64,
        registered_at: &mut [u8],
        n: u8,
        head: bool,
        tail: bool,
    ) -> usize {
        let z = self.z;
        let r_len = z.len();
        let first = prev[0] as usize;
        let last = prev[prev.len() - 1] as usize;

        let mut e = if head {
            // The gap before the first peak (flat envelope z[first] there) starts the list.
            let mut found: Vec<(usize, f64)> = Vec::new();
            self.edge_gap::<ORDERED>(0, first, z[first], &mut found);
            found.push((first, z[first]));
            let (e0, z0) = found[0];
            out[0] = e0 as u32;
            let mut e = Emitter {
                out,
                k: self.k,
                len: 1,
                sum: z0 * e0 as f64,
                last: e0,
                z_last: z0,
            };
            for &(c, zc) in &found[1..] {
                e.push(c, zc, true);
            }
            for &(c, _) in &found[..found.len() - 1] {
                registered_at[c] = n;
            }
            e
        } else {
            out[0] = first as u32;
            Emitter {
                out,
                k: self.k,
                len: 1,
                sum: *sum,
                last: first,
                z_last: z[first],
            }
        };

        // The gaps between peaks, the candidate of every window looked up.
        let state = (first, z[first]);
        let maxima = &self.maxima;
        inside::<ORDERED, _>(
            &prev[1..],
            state,
            |m| maxima.get(m),
            &mut e,
            registered_at,
            n,
            z,
        );

        if tail {
            // The gap after the last peak (flat envelope z[last] there) ends it.
            let mut found: Vec<(usize, f64)> = Vec::new();
            self.edge_gap::<ORDERED>(last, r_len - 1, z[last], &mut found);
            for &(c, zc) in &found {
                registered_at[c] = n;
                e.push(c, zc, true);
            }
            *sum = e.sum + e.z_last * (r_len - e.last) as f64;
        } else {
            *sum = e.sum;
        }
        e.len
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
            let (c, zc) = self.maxima.get(m);
            if c >= lo && c <= hi && (!ORDERED || zc <= w_prev) {
                found.push((c, zc));
            }
        }
    }
}

/// The gaps from the peak `a` (height `za`) to each of `bs` in turn, the candidate of window
/// `m` given by `argmax`; returns the last peak and its height.
#[inline(always)]
fn inside<const ORDERED: bool, F: Fn(usize) -> (usize, f64)>(
    bs: &[u32],
    (mut a, mut za): (usize, f64),
    argmax: F,
    e: &mut Emitter<'_>,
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
        // The first three windows from `m0` take the same test, without a branch: a window
        // past `m1` starts past `hi` (and may hold stale entries, hence `m <= m1`).
        for m in m0..m0 + 3 {
            let (c, v) = argmax(m);
            let ok = (m <= m1) & (c >= lo) & (c <= hi) & below(c, v);
            mark(registered_at, c, ok, n);
            e.push(c, v, ok);
        }
        if m1 > m0 + 2 {
            for m in m0 + 3..=m1 {
                let (c, v) = argmax(m);
                let ok = (c <= hi) & below(c, v);
                mark(registered_at, c, ok, n);
                e.push(c, v, ok);
            }
        }
        e.push_kept(b, zb);
        a = b;
        za = zb;
    }
    (a, za)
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
struct Emitter<'o> {
    out: &'o mut [u32],
    /// Windows of `2^k` samples.
    k: usize,
    len: usize,
    sum: f64,
    /// The last kept entry and its height.
    last: usize,
    z_last: f64,
}

impl Emitter<'_> {
    /// Window of `2^k` samples holding sample `r`.
    #[inline(always)]
    fn window(&self, r: usize) -> usize {
        r >> self.k
    }

    /// Appends an entry that is always kept (a previous level's peak).
    #[inline(always)]
    fn push_kept(&mut self, c: usize, zc: f64) {
        self.out[self.len] = c as u32;
        let g = (c - self.last) as f64;
        let za = self.z_last;
        self.sum += g * za + (zc - za) * (g - 1.0) / 2.0;
        self.last = c;
        self.z_last = zc;
        self.len += 1;
    }

    #[inline(always)]
    fn push(&mut self, c: usize, zc: f64, ok: bool) {
        self.out[self.len] = c as u32;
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

/// The highest sample (the first on ties) and its height of every window of `2^k` samples,
/// `1 <= k <= H`, for the two latest level-0 windows of `2^H` samples: level `k` keeps
/// `2 * 2^(H-k)` entries, window `m` at `m mod 2^(H-k+1)`. A window is built from its
/// samples by pairwise reduction, the right one winning only when strictly higher; the part
/// of the last window beyond the profile counts as minus infinity, which never wins.
pub(crate) struct WindowMaxima {
    height: usize,
    /// Where level `k`'s entries start (`k = 1..=H`).
    off: Vec<usize>,
    pos: Vec<u32>,
    val: Vec<f64>,
    /// The last window padded with minus infinity, when the profile ends inside it.
    padded: Vec<f64>,
}

impl WindowMaxima {
    pub(crate) fn new(height: usize) -> Self {
        let mut off = vec![0usize; height + 2];
        for k in 1..=height {
            off[k + 1] = off[k] + (2usize << (height - k));
        }
        let total = off[height + 1];
        Self {
            height,
            off,
            pos: vec![0; total],
            val: vec![f64::NEG_INFINITY; total],
            padded: Vec::new(),
        }
    }

    /// Builds the entries of level-0 window `w` (samples `w 2^H ..`) of `z`, and adds those
    /// samples to `stats` (in the same pass when the window is whole); false when one of them
    /// is not finite.
    pub(crate) fn build(&mut self, z: &[f64], w: usize, stats: &mut Stats) -> bool {
        let h = self.height;
        let start = w << h;
        let end = (start + (1 << h)).min(z.len());
        let whole = end - start == 1 << h;
        if (!whole || h == 0) && !stats.add(&z[start..end]) {
            return false;
        }
        if h == 0 {
            return true;
        }
        let src: &[f64] = if whole {
            &z[start..end]
        } else {
            self.padded.clear();
            self.padded.extend_from_slice(&z[start..end]);
            self.padded.resize(1 << h, f64::NEG_INFINITY);
            &self.padded
        };
        let slot = w & 1;
        // windows of two samples
        let half = 1usize << (h - 1);
        let base = self.off[1] + slot * half;
        let (pos, val) = (
            &mut self.pos[base..base + half],
            &mut self.val[base..base + half],
        );
        if whole {
            if !stats.add_pairs(src, start as u32, pos, val) {
                return false;
            }
        } else {
            for (j, ((p, v), pair)) in pos
                .iter_mut()
                .zip(val.iter_mut())
                .zip(src.chunks_exact(2))
                .enumerate()
            {
                let right = pair[1] > pair[0];
                // a pair past the profile's end points at its last sample, so that every
                // entry names a sample (the registration looks at windows past the end)
                *p = (start + 2 * j + right as usize).min(z.len() - 1) as u32;
                *v = if right { pair[1] } else { pair[0] };
            }
        }
        // each coarser level from the one below
        for k in 1..h {
            let count = 1usize << (h - k);
            let below = self.off[k] + slot * count;
            let above = self.off[k + 1] + slot * count / 2;
            let (pos_lo, pos_hi) = self.pos.split_at_mut(self.off[k + 1]);
            let (val_lo, val_hi) = self.val.split_at_mut(self.off[k + 1]);
            let above_pos = &mut pos_hi[above - self.off[k + 1]..][..count / 2];
            let above_val = &mut val_hi[above - self.off[k + 1]..][..count / 2];
            let below_pos = &pos_lo[below..below + count];
            let below_val = &val_lo[below..below + count];
            for ((p, v), (bp, bv)) in above_pos
                .iter_mut()
                .zip(above_val.iter_mut())
                .zip(below_pos.chunks_exact(2).zip(below_val.chunks_exact(2)))
            {
                let right = bv[1] > bv[0];
                *p = if right { bp[1] } else { bp[0] };
                *v = if right { bv[1] } else { bv[0] };
            }
        }
        true
    }

    /// The highest sample of level-0 window `w` (after [`Self::build`]).
    pub(crate) fn top(&self, w: usize) -> u32 {
        if self.height == 0 {
            return w as u32;
        }
        self.pos[self.off[self.height] + (w & 1)]
    }

    /// The entries of windows of `2^k` samples (`k >= 1`); a coarser window than the
    /// level-0 one holds the whole profile, as the level-0 window does.
    pub(crate) fn level(&self, k: usize) -> LevelMaxima<'_> {
        let k = k.min(self.height).max(1);
        let (a, b) = (self.off[k], self.off[k + 1]);
        LevelMaxima {
            pos: &self.pos[a..b],
            val: &self.val[a..b],
            mask: b - a - 1,
        }
    }
}

/// One level's entries of [`WindowMaxima`].
pub(crate) struct LevelMaxima<'a> {
    pos: &'a [u32],
    val: &'a [f64],
    mask: usize,
}

impl LevelMaxima<'_> {
    /// The highest sample of window `m` and its height.
    #[inline(always)]
    pub(crate) fn get(&self, m: usize) -> (usize, f64) {
        let i = m & self.mask;
        (self.pos[i] as usize, self.val[i])
    }
}
