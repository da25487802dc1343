use profile_core::Profile;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::decompose::finest_level;
use crate::{
    Decomposition, EnvelopeError, EnvelopeParams, Level, LevelSpec, decompose, decompose_owned,
    positive_finite,
};

/// How a long profile is cut into segments.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentSpec {
    /// The whole profile when it is at most 2 m long, else 1 m segments (`docs/method.md`,
    /// section 1).
    Auto,
    /// Always the whole profile.
    Whole,
    /// Segments of this length (m).
    Length(f64),
}

/// Mean and standard deviation across segments of the per-level numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelSpread {
    /// Level index.
    pub n: usize,
    /// Standard deviation of the mean envelope across segments (m).
    pub mean_envelope: f64,
    /// Standard deviation of the step (m).
    pub step: f64,
    /// Standard deviation of the displacement (m).
    pub displacement: f64,
    /// Standard deviation of the contact diameter (m).
    pub contact_diameter: f64,
    /// Standard deviation of the mean interval (m).
    pub mean_interval: f64,
}

/// A profile decomposed segment by segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentedDecomposition {
    /// Segment length used (m); the last segment may be up to 1.5 times longer.
    pub segment_length: f64,
    /// Per-segment decompositions, in order along the profile.
    pub segments: Vec<Decomposition>,
    /// Per-level mean across segments (counts are rounded means).
    pub mean: Vec<Level>,
    /// Per-level spread (standard deviation) across segments; zero for one segment.
    pub spread: Vec<LevelSpread>,
}

/// Sample ranges of the segments: equal segments of `seg` samples, a remainder shorter than
/// half a segment joining the last one.
fn segment_ranges(samples: usize, seg: usize) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    if seg >= samples {
        out.push(0..samples);
        return out;
    }
    let mut start = 0;
    while start < samples {
        let mut end = (start + seg).min(samples);
        if samples - end <= seg / 2 {
            end = samples;
        }
        out.push(start..end);
        start = end;
    }
    out
}

/// Decomposes a (possibly long) profile by segments, in parallel with rayon; every segment
/// uses the same level count, fixed from the nominal segment length. The result is identical
/// whatever the number of threads.
pub fn decompose_segmented(
    profile: &Profile,
    params: &EnvelopeParams,
    segments: SegmentSpec,
) -> Result<SegmentedDecomposition, EnvelopeError> {
    let total = profile.length();
    let seg_len = match segments {
        SegmentSpec::Whole => total,
        SegmentSpec::Auto => {
            if total <= 2.0 + 1e-12 {
                total
            } else {
                1.0
            }
        }
        SegmentSpec::Length(l) => {
            positive_finite(
                "segment",
                l,
                "the segment length must be positive and finite",
            )?;
            l.min(total)
        }
    };
    let seg = ((seg_len / profile.dx).round() as usize).max(3);
    let ranges = segment_ranges(profile.len(), seg);
    let seg_params = segment_params(params, profile.dx, seg)?;
    let segments: Vec<Decomposition> = ranges
        .into_par_iter()
        .map(|r| {
            let p = Profile {
                dx: profile.dx,
                z: profile.z[r].to_vec(),
            };
            decompose_owned(p, &seg_params)
        })
        .collect::<Result<_, _>>()?;
    let levels: Vec<&[Level]> = segments.iter().map(|d| d.levels.as_slice()).collect();
    let (mean, spread) = summarise(&levels);
    Ok(SegmentedDecomposition {
        segment_length: seg as f64 * profile.dx,
        segments,
        mean,
        spread,
    })
}

/// Every segment's parameters: the level count fixed from the nominal segment of `seg`
/// samples.
fn segment_params(
    params: &EnvelopeParams,
    dx: f64,
    seg: usize,
) -> Result<EnvelopeParams, EnvelopeError> {
    let big_n = finest_level(params.levels, dx, seg)?;
    Ok(EnvelopeParams {
        levels: LevelSpec::Levels(big_n),
        ..params.clone()
    })
}

/// The segment length asked for, checked: `None` for the whole profile.
fn asked_length(segments: SegmentSpec) -> Result<Option<f64>, EnvelopeError> {
    match segments {
        SegmentSpec::Whole => Ok(None),
        SegmentSpec::Auto => Ok(Some(AUTO_SEGMENT)),
        SegmentSpec::Length(l) => {
            positive_finite(
                "segment",
                l,
                "the segment length must be positive and finite",
            )?;
            Ok(Some(l))
        }
    }
}

/// Segment length of [`SegmentSpec::Auto`] on profiles longer than [`AUTO_WHOLE`] (m).
const AUTO_SEGMENT: f64 = 1.0;
/// Longest profile [`SegmentSpec::Auto`] keeps whole (m).
const AUTO_WHOLE: f64 = 2.0;

/// A segment cut from a [`SegmentStream`], ready to decompose.
#[derive(Debug, Clone)]
pub struct StreamSegment {
    /// Segment number, from 0 along the profile.
    pub index: usize,
    /// Index of its first sample in the whole profile.
    pub start: usize,
    /// Its samples.
    pub profile: Profile,
    params: EnvelopeParams,
}

impl StreamSegment {
    /// The decomposition of the segment, as [`decompose_segmented`] gives it.
    pub fn decompose(&self) -> Result<Decomposition, EnvelopeError> {
        decompose(&self.profile, &self.params)
    }

    /// [`Self::decompose`], the segment's heights moved into the result instead of copied
    /// (see [`decompose_owned`]).
    pub fn into_decomposition(self) -> Result<Decomposition, EnvelopeError> {
        decompose_owned(self.profile, &self.params)
    }
}

/// [`decompose_segmented`] for a profile that arrives in pieces (a survey read from a file
/// longer than memory): the same segments, with the same level count and the same results,
/// handed out as soon as they are complete, so that memory stays bounded by about one and a
/// half segments plus the unread piece.
///
/// A segment is complete when more than half a segment has arrived after it: only then is it
/// certain not to be the last one, which takes a remainder shorter than half a segment.
/// [`SegmentSpec::Auto`] keeps the profile whole until it is longer than 2 m, and
/// [`SegmentSpec::Whole`] keeps everything (bounded memory needs segments).
///
/// ```
/// use envelope::{EnvelopeParams, SegmentSpec, SegmentStream, decompose_segmented};
/// use profile_core::Profile;
/// let z: Vec<f64> = (0..5000).map(|r| ((r * 37) % 101) as f64 * 1e-5).collect();
/// let params = EnvelopeParams::default();
/// let mut stream = SegmentStream::new(1e-3, &params, SegmentSpec::Length(0.4)).unwrap();
/// let mut done = Vec::new();
/// for piece in z.chunks(700) {
///     stream.push(piece);
///     done.extend(stream.take_ready());
/// }
/// let (last, length) = stream.finish().unwrap();
/// done.extend(last);
/// let whole = decompose_segmented(&Profile::new(1e-3, z).unwrap(), &params, SegmentSpec::Length(0.4)).unwrap();
/// assert_eq!(done.len(), whole.segments.len());
/// assert_eq!(length, whole.segment_length);
/// for (s, d) in done.iter().zip(&whole.segments) {
///     assert_eq!(&s.decompose().unwrap(), d);
/// }
/// ```
#[derive(Debug, Clone)]
pub struct SegmentStream {
    dx: f64,
    params: EnvelopeParams,
    /// Segment length asked for (m); `None`: the whole profile.
    asked: Option<f64>,
    /// Whether [`SegmentSpec::Auto`] (whole up to 2 m).
    auto: bool,
    /// Once fixed: samples a segment, and its parameters.
    cut: Option<(usize, EnvelopeParams)>,
    /// Samples not yet handed out; `buffer[0]` is sample `start` of the profile.
    buffer: Vec<f64>,
    start: usize,
    next_index: usize,
}

impl SegmentStream {
    /// A stream of samples at spacing `dx` (m), cut as [`decompose_segmented`] would.
    pub fn new(
        dx: f64,
        params: &EnvelopeParams,
        segments: SegmentSpec,
    ) -> Result<Self, EnvelopeError> {
        positive_finite("dx", dx, "the sample spacing must be positive and finite")?;
        let asked = asked_length(segments)?;
        // Checks the level parameters now rather than at the first segment.
        finest_level(params.levels, dx, 3)?;
        Ok(Self {
            dx,
            params: params.clone(),
            asked,
            auto: segments == SegmentSpec::Auto,
            cut: None,
            buffer: Vec::new(),
            start: 0,
            next_index: 0,
        })
    }

    /// Samples received so far.
    pub fn samples(&self) -> usize {
        self.start + self.buffer.len()
    }

    /// Appends samples.
    pub fn push(&mut self, z: &[f64]) {
        self.buffer.extend_from_slice(z);
    }

    /// Fixes the segment length once the profile is known to be at least that long (the
    /// whole-profile length only caps a segment longer than the profile).
    fn decide(&mut self) -> Result<(), EnvelopeError> {
        if self.cut.is_some() {
            return Ok(());
        }
        let Some(asked) = self.asked else {
            return Ok(());
        };
        let total = self.samples() as f64 * self.dx;
        let ready = if self.auto {
            total > AUTO_WHOLE + 1e-12
        } else {
            total >= asked
        };
        if ready {
            let seg = ((asked / self.dx).round() as usize).max(3);
            self.cut = Some((seg, segment_params(&self.params, self.dx, seg)?));
        }
        Ok(())
    }

    fn cut_off(&mut self, len: usize, params: &EnvelopeParams) -> StreamSegment {
        let rest = self.buffer.split_off(len);
        let z = std::mem::replace(&mut self.buffer, rest);
        let s = StreamSegment {
            index: self.next_index,
            start: self.start,
            profile: Profile { dx: self.dx, z },
            params: params.clone(),
        };
        self.start += len;
        self.next_index += 1;
        s
    }

    /// The segments completed so far, in order.
    pub fn take_ready(&mut self) -> Vec<StreamSegment> {
        let mut out = Vec::new();
        // An invalid level count was refused in `new`; `decide` cannot fail afterwards.
        if self.decide().is_err() {
            return out;
        }
        let Some((seg, params)) = self.cut.clone() else {
            return out;
        };
        if self.buffer.len() > seg + seg / 2 {
            // Cut in one go, then hand out: the buffer is shifted once.
            let count = (self.buffer.len() - seg / 2 - 1) / seg;
            let rest = self.buffer.split_off(count * seg);
            let all = std::mem::replace(&mut self.buffer, rest);
            for piece in all.chunks(seg) {
                out.push(StreamSegment {
                    index: self.next_index,
                    start: self.start,
                    profile: Profile {
                        dx: self.dx,
                        z: piece.to_vec(),
                    },
                    params: params.clone(),
                });
                self.start += seg;
                self.next_index += 1;
            }
        }
        out
    }

    /// The profile has ended: the remaining segments (the last one takes a remainder shorter
    /// than half a segment; a profile shorter than the segment is one segment), and the
    /// segment length (m) as [`SegmentedDecomposition::segment_length`].
    pub fn finish(mut self) -> Result<(Vec<StreamSegment>, f64), EnvelopeError> {
        let mut out = self.take_ready();
        let (seg, params) = match self.cut.clone() {
            Some(c) => c,
            None => {
                // Not longer than the segment asked for (or whole): one segment of it all.
                let total = self.samples() as f64 * self.dx;
                let seg_len = match self.asked {
                    Some(l) if !self.auto => l.min(total),
                    _ => total,
                };
                let seg = ((seg_len / self.dx).round() as usize).max(3);
                (seg, segment_params(&self.params, self.dx, seg)?)
            }
        };
        if !self.buffer.is_empty() {
            let len = self.buffer.len();
            out.push(self.cut_off(len, &params));
        }
        Ok((out, seg as f64 * self.dx))
    }

    /// Segment length (m) once fixed.
    pub fn segment_length(&self) -> Option<f64> {
        self.cut.as_ref().map(|(seg, _)| *seg as f64 * self.dx)
    }
}

fn mean_std(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = v.clone().count() as f64;
    let m = v.clone().sum::<f64>() / n;
    let var = v.map(|x| (x - m) * (x - m)).sum::<f64>() / n;
    (m, var.sqrt())
}

/// Per-level mean and spread (standard deviation) across segments, as in
/// [`SegmentedDecomposition::mean`] and [`SegmentedDecomposition::spread`]; `segments` holds
/// every segment's levels (all with the same count), in order.
pub fn summarise(segments: &[&[Level]]) -> (Vec<Level>, Vec<LevelSpread>) {
    let Some(first) = segments.first() else {
        return (Vec::new(), Vec::new());
    };
    let levels = first.len();
    let mut mean = Vec::with_capacity(levels);
    let mut spread = Vec::with_capacity(levels);
    for n in 0..levels {
        let col = |f: fn(&Level) -> f64| mean_std(segments.iter().map(move |s| f(&s[n])));
        let (me, se) = col(|l| l.mean_envelope);
        let (ms, ss) = col(|l| l.step);
        let (md, sd) = col(|l| l.displacement);
        let (mc, sc) = col(|l| l.contact_diameter);
        let (mi, si) = col(|l| l.mean_interval);
        let (mp, _) = col(|l| l.peaks as f64);
        let (mk, _) = col(|l| l.contacts as f64);
        let l0 = &first[n];
        mean.push(Level {
            n,
            q: l0.q,
            search_length: l0.search_length,
            peaks: mp.round() as usize,
            mean_envelope: me,
            step: ms,
            displacement: md,
            contacts: mk.round() as usize,
            contact_diameter: mc,
            mean_interval: mi,
        });
        spread.push(LevelSpread {
            n,
            mean_envelope: se,
            step: ss,
            displacement: sd,
            contact_diameter: sc,
            mean_interval: si,
        });
    }
    (mean, spread)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_cover_and_merge_short_tail() {
        let r = segment_ranges(1050, 100);
        assert_eq!(r.len(), 10);
        assert_eq!(r.last().unwrap().end, 1050);
        let r = segment_ranges(1060, 100);
        assert_eq!(r.len(), 11);
        assert_eq!(r.iter().map(|r| r.len()).sum::<usize>(), 1060);
    }
}
