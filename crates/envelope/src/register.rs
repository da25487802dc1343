//! A level's registration (`docs/method.md`, section 2, eq. 5): the candidates of the windows
//! that meet the middle thirds of the previous level's gaps, tested without data-dependent
//! branches into the merged peak list, then the list's closed-form envelope sum and the count
//! of every entry (a peak registered at level `n` is in the lists of the levels `n` to
//! `N - 1`, so the counts give the registration levels).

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
    /// region's merged list is written to the front of `out` (a power of two of entries, at
    /// least `prev`'s span plus four). `sum` carries the level's envelope sum from the
    /// regions before, in the reference's order: the region that holds the profile's start (`head`) starts it with
    /// the flat part before the first peak, the one that holds its end (`tail`) closes it
    /// with the flat part after the last. Every entry of the merged list but the first (and
    /// that one too in the `head` region, where it may be new) adds one to its count in
    /// `scratch`: a peak registered at level `n` is in the lists of levels `n` to `N - 1`, so
    /// the counts give the registration levels ([`crate::decompose`]). Returns the length of
    /// the merged list.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn region(
        &self,
        prev: &[u32],
        out: &mut [u32],
        sum: &mut f64,
        scratch: &mut Scratch,
        head: bool,
        tail: bool,
    ) -> usize {
        match self.rule {
            PeakRule::MiddleThird => self.walk::<false>(prev, out, sum, scratch, head, tail),
            PeakRule::Ordered => self.walk::<true>(prev, out, sum, scratch, head, tail),
        }
    }

    /// The region's merged list first (candidates written past its end and kept by advancing
    /// its length), then its envelope sum and the counts of its entries in one walk over the
    /// kept entries: a dropped candidate costs no arithmetic, and the sum adds the kept gaps'
    /// terms in the reference's order.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn walk<const ORDERED: bool>(
        &self,
        prev: &[u32],
        out: &mut [u32],
        sum: &mut f64,
        scratch: &mut Scratch,
        head: bool,
        tail: bool,
    ) -> usize {
        let z = self.z;
        let r_len = z.len();
        let first = prev[0] as usize;
        let last = prev[prev.len() - 1] as usize;

        let mut len = 0;
        let mut found: Vec<usize> = Vec::new();
        if head {
            // The gap before the first peak (flat envelope z[first] there) starts the list.
            self.edge_gap::<ORDERED>(0, first, z[first], &mut found);
            for &c in &found {
                out[len] = c as u32;
                len += 1;
            }
        }
        out[len] = first as u32;
        len += 1;
        len = self.gaps::<ORDERED>(&prev[1..], first, out, len);
        if tail {
            // The gap after the last peak (flat envelope z[last] there) ends it.
            found.clear();
            self.edge_gap::<ORDERED>(last, r_len - 1, z[last], &mut found);
            for &c in &found {
                out[len] = c as u32;
                len += 1;
            }
        }

        // Outside the head region the first entry is a level-0 peak, counted in the region
        // before (or the chunk before).
        let e0 = out[0] as usize;
        if head {
            let mask = scratch.counts.len() - 1;
            scratch.counts[e0 & mask] += 1;
        }
        let s = if head { z[e0] * e0 as f64 } else { *sum };
        let s = sum_and_count(z, &out[..len], scratch, s);
        *sum = if tail {
            let at = out[len - 1] as usize;
            s + z[at] * (r_len - at) as f64
        } else {
            s
        };
        len
    }

    /// The candidates registered in the gap before the first peak or after the last, where the
    /// previous envelope is flat at `w_prev`.
    #[inline(always)]
    fn edge_gap<const ORDERED: bool>(
        &self,
        a: usize,
        b: usize,
        w_prev: f64,
        found: &mut Vec<usize>,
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
                found.push(c);
            }
        }
    }

    /// The gaps from the peak `a` to each of `bs` in turn: every gap's candidates that meet
    /// its middle third (and, for the ordered rule, stand on or below its chord) and then its
    /// end appended to `out` (whose length is a power of two) from `len`; returns the new
    /// length.
    ///
    /// With `d = b - a` and `f = floor(2d/3)`, `ceil(d/3) = d - f`, so the middle third is
    /// `[b - f, a + f]`: one multiplication a gap. It holds `2f - d + 1` samples (none when
    /// `d = 1`), and `c` lies in it when `c - (b - f)`, wrapping, is below that count.
    #[inline(never)]
    fn gaps<const ORDERED: bool>(
        &self,
        bs: &[u32],
        a: usize,
        out: &mut [u32],
        mut len: usize,
    ) -> usize {
        let z = self.z;
        let maxima = &self.maxima;
        let k = self.k;
        debug_assert!(out.len().is_power_of_two());
        // `i & mask` is in bounds without a check; the caller sizes `out` for the list
        let mask = out.len() - 1;
        let mut a = a as u32;
        for &b in bs {
            let d = b - a;
            let f = two_thirds(d);
            let lo = b - f;
            let hi = a + f;
            let count = hi.wrapping_add(1).wrapping_sub(lo);
            let m0 = (lo >> k) as usize;
            // below the chord a-b (the previous envelope) when the rule asks for it
            let candidate = |m: usize| {
                if ORDERED {
                    let (c, zc) = maxima.get(m);
                    let (za, zb) = (z[a as usize], z[b as usize]);
                    let chord = za + (zb - za) * (c as f64 - a as f64) / (b as f64 - a as f64);
                    (c as u32, zc <= chord)
                } else {
                    (maxima.position(m) as u32, true)
                }
            };
            // The first three windows from `m0` take the same test, without a branch. A
            // window past the last one meeting the middle third starts past it, and so does
            // its candidate (a window past the profile's end names its last sample, past
            // every middle third); one that the two level-0 windows held do not cover yet
            // (or no longer) holds a candidate of two level-0 windows before, at least
            // 2^(k+1) samples before the middle third's start (windows of `2^k <= 2^(H-1)`
            // samples), or the initial sample 0, which no middle third holds. When the
            // windows are as long as the profile (`k >= H`, one window), the others repeat
            // its candidate, a level-0 peak and so an end of every gap, or hold sample 0.
            // So the middle-third test alone decides.
            for m in m0..m0 + 3 {
                let (c, below) = candidate(m);
                out[len & mask] = c;
                len += ((c.wrapping_sub(lo) < count) & below) as usize;
            }
            let m1 = (hi >> k) as usize;
            if m1 > m0 + 2 {
                // the windows strictly after the first start inside the middle third
                for m in m0 + 3..=m1 {
                    let (c, below) = candidate(m);
                    out[len & mask] = c;
                    len += ((c <= hi) & below) as usize;
                }
            }
            out[len & mask] = b;
            len += 1;
            a = b;
        }
        len
    }
}

/// The walk's buffers: every sample's count of the lists that hold it, and the heights and
/// the closed-form terms of a list.
pub(crate) struct Scratch {
    /// Sample `c`'s count at `c mod len` (a power of two, at least a region's span).
    pub(crate) counts: Vec<u8>,
    heights: Vec<f64>,
    terms: Vec<f64>,
}

impl Scratch {
    /// Buffers for lists of at most `entries` (a power of two).
    pub(crate) fn new(entries: usize) -> Self {
        debug_assert!(entries.is_power_of_two());
        Self {
            counts: vec![0; entries],
            heights: vec![0.0; entries],
            terms: vec![0.0; entries],
        }
    }

    /// Moves the counts of the samples `start..start + levels.len()` (a region's) into
    /// `levels` as registration levels, `n` less the count, and clears them.
    pub(crate) fn settle(&mut self, start: usize, levels: &mut [u8], n: u8) {
        let mask = self.counts.len() - 1;
        let mut i = 0;
        while i < levels.len() {
            let at = (start + i) & mask;
            let run = (self.counts.len() - at).min(levels.len() - i);
            for (l, c) in levels[i..i + run]
                .iter_mut()
                .zip(&mut self.counts[at..at + run])
            {
                *l = n - *c;
                *c = 0;
            }
            i += run;
        }
    }
}

/// `s` plus the envelope's sum over the gaps of `list` (sorted, at least one entry, at most
/// the scratch's length), the gaps' closed-form terms added in order, and one added to the
/// count of each of `list`'s entries after the first.
///
/// The heights are gathered and the entries counted first, then every gap's term is
/// computed (a loop without dependencies, which vectorises) and then the terms are added one
/// after the other: the same operations on the same numbers as a single loop.
#[inline(always)]
fn sum_and_count(z: &[f64], list: &[u32], scratch: &mut Scratch, mut s: f64) -> f64 {
    let gaps = list.len() - 1;
    let mask = scratch.counts.len() - 1;
    let heights = &mut scratch.heights[..list.len()];
    let counts = &mut scratch.counts;
    heights[0] = z[list[0] as usize];
    for (h, &c) in heights[1..].iter_mut().zip(&list[1..]) {
        *h = z[c as usize];
        counts[c as usize & mask] += 1;
    }
    let terms = &mut scratch.terms[..gaps];
    for ((t, (&a, &b)), (&za, &zb)) in terms
        .iter_mut()
        .zip(list[..gaps].iter().zip(&list[1..]))
        .zip(heights[..gaps].iter().zip(&heights[1..]))
    {
        // a gap's length in 32 bits converts to a float in one instruction
        let g = f64::from(b - a);
        *t = g * za + (zb - za) * (g - 1.0) / 2.0;
    }
    // four terms a step, still one after the other, so that the loop's own work is shared
    let quads = terms.chunks_exact(4);
    let rest = quads.remainder();
    for q in quads {
        s += q[0];
        s += q[1];
        s += q[2];
        s += q[3];
    }
    for &t in rest {
        s += t;
    }
    s
}

/// `floor(2d/3)` for every 32-bit `d`: `0xAAAA_AAAB = (2^33 + 1)/3`, so the product over
/// `2^32` is `2d/3 + d/(3 2^32)`, whose excess is below the gap of at least `1/3` between
/// `2d/3` and the next integer.
#[inline(always)]
pub(crate) fn two_thirds(d: u32) -> u32 {
    ((u64::from(d) * 0xAAAA_AAAB) >> 32) as u32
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
    #[inline(always)]
    pub(crate) fn build(&mut self, z: &[f64], w: usize, stats: &mut Stats) -> bool {
        let h = self.height;
        let start = w << h;
        let end = (start + (1 << h)).min(z.len());
        let whole = end - start == 1 << h;
        // a whole window of four samples or more takes the pairs and the statistics in one pass
        let paired = whole && h >= 2;
        if !paired && !stats.add(&z[start..end]) {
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
        if paired {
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
            highest_of_pairs(below_pos, below_val, above_pos, above_val);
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
        }
    }
}

/// The higher of every pair of entries `(2j, 2j + 1)` of `pos`/`val` into entry `j` of
/// `above_pos`/`above_val`, the right one only when strictly higher. Indexed, so that the
/// compiler sees the stride-two loads and vectorises them.
#[inline(always)]
fn highest_of_pairs(pos: &[u32], val: &[f64], above_pos: &mut [u32], above_val: &mut [f64]) {
    let half = above_pos.len();
    let (pos, val, above_val) = (&pos[..2 * half], &val[..2 * half], &mut above_val[..half]);
    for j in 0..half {
        let (a, b) = (val[2 * j], val[2 * j + 1]);
        let right = b > a;
        above_val[j] = if right { b } else { a };
        above_pos[j] = if right { pos[2 * j + 1] } else { pos[2 * j] };
    }
}

/// One level's entries of [`WindowMaxima`], a power of two of them: window `m` at
/// `m mod len`, taken as `m & (len - 1)`, which the compiler sees is in bounds.
pub(crate) struct LevelMaxima<'a> {
    pos: &'a [u32],
    val: &'a [f64],
}

impl LevelMaxima<'_> {
    /// The highest sample of window `m`.
    #[inline(always)]
    pub(crate) fn position(&self, m: usize) -> usize {
        self.pos[m & (self.pos.len() - 1)] as usize
    }

    /// The highest sample of window `m` and its height.
    #[inline(always)]
    pub(crate) fn get(&self, m: usize) -> (usize, f64) {
        let i = m & (self.pos.len() - 1);
        (self.pos[i] as usize, self.val[i & (self.val.len() - 1)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-multiplication `floor(2d/3)` against the division, over the small gaps
    /// exhaustively and at the top of the 32-bit range, with the middle third it gives.
    #[test]
    fn two_thirds_is_the_division() {
        let tops = (0..1 << 16).map(|i| u32::MAX - i);
        for d in (0..1u32 << 20).chain(tops).chain([1 << 31, (1 << 31) + 1]) {
            let f = two_thirds(d);
            assert_eq!(f, ((2 * u64::from(d)) / 3) as u32, "d = {d}");
            // d - f is ceil(d/3)
            assert_eq!(u64::from(d - f), u64::from(d).div_ceil(3), "d = {d}");
        }
        // the gap of 7 samples after a = 10: 3(c - a) in [7, 14] for c in 13..=14
        let (a, b) = (10u32, 17u32);
        let f = two_thirds(b - a);
        assert_eq!((b - f, a + f), (13, 14));
    }

    /// The counts of a region's samples become `n` less the count and are cleared, across
    /// the end of the ring.
    #[test]
    fn settle_wraps_and_clears() {
        let mut s = Scratch::new(8);
        for (c, count) in [(6usize, 3u8), (7, 1), (8, 2), (10, 4)] {
            s.counts[c & 7] = count;
        }
        let mut levels = [0u8; 6];
        s.settle(5, &mut levels, 11);
        // samples 5..11: counts 0, 3, 1, 2, 0, 4
        assert_eq!(levels, [11, 8, 10, 9, 11, 7]);
        assert!(s.counts.iter().all(|&c| c == 0));
    }
}
