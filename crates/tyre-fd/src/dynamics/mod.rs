//! # Belt dynamics under the moving contact forces (eq. 23, 24a, 24b)
//!
//! ## Equations
//!
//! One-dimensional belt of unit width ([`DynamicsVariant::OneD`], eq. 23, with the sidewall
//! foundation of eq. 16 and the damping below; `docs/method.md`, section 8):
//!
//! $$ M w_{tt} + c\ \dot w - N w_{xx} + K_w w + \frac{E^\ast}{D} w_{r0}(x,t)\ w
//!    = \frac{E^\ast}{D} w_r(x,t), $$
//!
//! $w_{r0} = 1$ where $w_r > 0$ and 0 elsewhere,
//!
//! with the penetration $w_r(x,t) = \max(0, w_{NL}(x_r - c_r t) + w_s(x))$ of eq. 22
//! ([`crate::penetration::penetration`]). Two-dimensional belt ([`DynamicsVariant::TwoD`],
//! eq. 24a with the moving stiffness of eq. 23 kept):
//!
//! $$ M w_{tt} + c\ \dot w - N_x w_{xx} - N_y w_{yy} + K_w w + \frac{E^\ast}{D} w_{r0,q}\ w
//!    = E^\ast \sum_q w_{rq}(x,t)\ \delta(y - y_q), $$
//!
//! each strip $q$ of width $D$ reading its own track (eq. 24b: its own profile or the same
//! profile from a shifted start $x_q$). The paper writes the right side of eq. 24a as
//! $(E^\ast /D)\sum_q w_{rq}\ \delta(y - q\Delta)$; with the y grid spacing equal to the strip
//! width, the discrete delta is $1/D$ on strip $q$'s cell, which is the load
//! $(E^\ast /D)\ w_{rq}$ per area on that cell: the 1-D load of eq. 23 on each strip. (The
//! extra $1/D$ of the paper's form would not have the units of pressure.) Linear variant
//! ([`DynamicsVariant::Linear`], eq. 24a as printed): the moving stiffness
//! $(E^\ast /D)\ w_{r0}$ is replaced by the steady $K_d(x)$ of the static solution on every
//! contact strip, so the matrix is constant.
//!
//! The belt across: `tracks` strips of width $D$ (`TyreParams::strip_width`), so the belt is
//! $n_q D$ wide, plus [`DynamicsParams::margin_strips`] free cells of width $D$ either side
//! (default 0: the belt ends at the tread edges; the free edge has $N_y w_y = 0$). The 1-D
//! belt carries the tyre width $b$ (`TyreParams::width`) and reads track 0.
//!
//! ## Static preload: the belt moves about its static position
//!
//! The printed eq. 23 drives a flat, unloaded belt with the whole contact pressure
//! $(E^\ast /D)\ w_r$; only the sidewall foundation $K_w$ and the tension hold it, so the belt
//! wraps itself round the road and the contact force it transmits is what $K_w$ and the
//! tension carry, a few per cent of the wheel load (53 N for a 2500 N wheel on the embedded
//! default surface). The static belt of eq. 16-19 already carries the static pressure
//! $p_s(x)$ (inflation against the road, `static_patch`), so by linearity the belt displacement
//! is the static one plus $w$, and $w$ obeys
//!
//! $$ M w_{tt} + c\ \dot w + K_0 w + K_c w = \frac{E^\ast}{D} w_r - p_s(x) , $$
//!
//! with $w_r$ the penetration of eq. 22 at the static envelope $w_s(x)$ and the contact
//! force per area $(E^\ast /D)\ w_r - K_c w$ (the linearised $(E^\ast /D)\max(0, w_{NL} + w_s -
//! w)$). [`DynamicsInput::static_pressure`] is that $p_s$ ([`DynamicsInput::from_tracks`]
//! takes the static solution's); empty, the printed form. Over a whole pass every patch node
//! meets every road sample once, so the time mean of the load on node $x_i$ of strip $q$ is
//! $(E^\ast /D)\ g_q(w_s(x_i)) - p_s(x_i)$, $g_q$ the mean penetration of track $q$. Under the
//! consistent road law (`road_law::ConsistentRoadLaw`, `docs/method.md` section 9) the mean over
//! the strips of $(E^\ast /D)\ g_q(w_s)$ is $p_s$ itself, the mean load is zero, the belt's mean
//! displacement is zero up to the strips' differences and the nonlinearity of the moving
//! stiffness, and the time mean of the total contact force is the wheel load for the linear
//! belt. The moving stiffness is not linear in that sense: the belt yields where it meets
//! contacts (its displacement is largest where $w_{r0} = 1$), so with the axle held where the
//! static solution puts it the mean contact force falls short of the load. The 1-D belt
//! stands on track 0 alone, so it reads the static envelope of track 0's own law
//! (`Tracks::repeated`, `rolling::Prepared::statics_for`); each strip stands for $b/Q$ of the
//! belt, the width the force pass gives a track.
//!
//! ## The axle settles under its load ([`Axle::Settled`], the default)
//!
//! The axle carries the wheel load. Lowering it by $a$ moves the road a uniform $a$ towards
//! the rim in the rim's frame, where $w$ is measured: the penetration reads
//! $\max(0, w_{NL} + w_s(x) + a)$ on the static patch's nodes ([`DynamicsInput::approach`]).
//! The wheel's own motion on the tyre (wheel hop, 10-15 Hz) is far below the texture
//! frequencies the belt resolves, so over a pass the axle stands still where the load is
//! carried: $a$ is constant over the run, found by a secant iteration on the mean contact
//! force over one whole pass of the longest track (the run itself when it is no longer;
//! a longer run then follows at that $a$), started from $dF/da$ of the static belt under the
//! first instant's contacts, until the mean is [`DynamicsResult::static_force`] (the load
//! the static pressure carries on the belt grid) to [`DynamicsParams::settle_tolerance`].
//! [`Axle::Held`] keeps $a$ = [`DynamicsInput::approach`] (0 by default, the first reading).
//! `tyre-contact rolling --load 2500 --dynamics 1d|2d|linear --json` on the embedded
//! default, one whole pass (1000 steps): mean contact force over the load
//! (`dynamics.mean_over_load`) held 0.86632 (1-D), 0.95461 (2-D), 0.99964 (linear); settled
//! 0.99966 (a = 0.504 mm, 6 runs), 0.99960 (a = 0.251 mm, 5 runs), 0.99964 (a = 0, 1 run),
//! against 53 N / 2500 N = 0.021 for the printed form; the static pressure on the belt grid
//! carries 0.99960 of the load (`crates/tyre-contact/tests/cli_rolling.rs`, asserted within
//! 2 % for every variant).
//!
//! Sign: $w$ is positive into the tyre, as in the static solution; the road moves towards
//! $-x$ (the node at $x_i = i\ \Delta x$ reads road sample `start_q + i + n` at step $n$,
//! wrapping around), so the leading edge is at $+x$.
//!
//! ## Damping (an estimate)
//!
//! Rayleigh damping of the free belt, $c\ \dot w = \alpha M w_t + \beta K_0 w_t$ with
//! $K_0 = -N_x \partial_{xx} - N_y \partial_{yy} + K_w$, giving the modal damping ratio
//! $\zeta(\omega) = \alpha/(2\omega) + \beta\omega/2$; $\alpha, \beta$ are set so that
//! $\zeta = \zeta_0$ at both ends of [`DynamicsParams::damping_band_hz`]. The default
//! $\zeta_0 = 0.03$ at 200 Hz and 2 kHz (so 1.7 % to 3 % in between) follows
//! the belt modal damping of a few percent of critical that experimental modal analyses of
//! car tyres report (typically 1 % to 5 % for the belt modes up to a few hundred hertz,
//! e.g. Kindt, Sas and Desmet, Optics and Lasers in Engineering 47, 2009, on rolling tyres);
//! it is an estimate, not a fit. The tread rubber's loss is not modelled separately.
//!
//! ## Numerics
//!
//! Second-order central differences in space (belt spacing = the road's sample spacing
//! $\Delta x$ along, the strip width $D$ across, cell-centred so that the free edges are
//! exact and the operator symmetric), Newmark average acceleration in time
//! ([`belt::Belt`], unconditionally stable, period error $O(\Delta t^2)$, no numerical
//! damping). The road moves one sample per time step by default, $\Delta t = \Delta x / c_r$;
//! any other [`DynamicsParams::time_step`] resamples the road by linear interpolation.
//!
//! The effective matrix
//! $K_0(1 + 2\beta/\Delta t) + M(4/\Delta t^2 + 2(\alpha+\sigma)/\Delta t) + K_c$ is sparse (5-point stencil), symmetric positive definite, and is factored by faer's
//! sparse Cholesky (AMD ordering, symbolic analysis once):
//!
//! - Linear variant: $K_c = K_d(x)$ is constant, the matrix is factored once and a step is
//!   one pair of sparse triangular solves plus O(n) vector work.
//! - Linear variant without margin strips ([`BeltSolver::Auto`] picks it): $K_d$ is then the
//!   same on every strip, the operator separates, and [`modal::ModalBelt`] solves the same
//!   discrete system exactly in cosine modes across the belt: $n_y$ tridiagonal systems
//!   along x, factored once, two recurrences a step, the state kept in modal coordinates
//!   (only the patch rows' load is transformed each step). It equals the sparse path to
//!   round-off (3.5e-14 over 400 steps, `tests/it/dynamics.rs`) at about a ninth of its cost.
//! - Moving stiffness (1-D, 2-D): only the diagonal at the contact nodes changes, and only on
//!   the rows under the patch. The default ([`BeltSolver::Auto`] = [`BeltSolver::Split`])
//!   splits the belt at the patch ([`split::SplitBelt`]): outside the patch rows the belt is
//!   the free belt, which separates in cosine modes across, so it is kept in modal
//!   coordinates and eliminated exactly onto the patch's end rows (a constant correction of
//!   their diagonal blocks and two recurrences a step, as on the modal path); the patch rows
//!   are solved as strips along x, each strip's tridiagonal system refactored exactly when
//!   the contact set changes, and the weak coupling across ($\kappa N_y/\Delta y^2$ against
//!   the mass term $4M/\Delta t^2$) by red-black Gauss-Seidel sweeps over the strips, started
//!   from Newmark's predictor of the new displacement, until a rigorous bound on the
//!   remaining error (from the sweep's contraction bound $\theta$, 0.133 on the bench's
//!   grid) is below 1e-15 of the displacement: 7 sweeps a step on the bench's case. It equals the sparse Cholesky to 1e-13 over 300 steps with a contact set
//!   changing every step, and whole runs to 1e-12 (`tests/it/dynamics.rs`). The step runs
//!   compiled for AVX2 where the CPU has it (pulp's runtime dispatch; the same operations in
//!   the same order, so the same numbers), every pass over whole vector registers (the rows
//!   padded to a multiple of four slots). Where the sweeps would contract slowly
//!   ($\theta$ > [`split::AUTO_MAX_CONTRACTION`] = 0.25, e.g. a 2 mm grid, whose longer step
//!   weakens the mass term) `Auto` takes [`BeltSolver::Block`], which factors the
//!   block-tridiagonal matrix from both ends ([`block::BlockFactor`]): the pivots of the free
//!   belt left and right of the patch are computed once, and a change of the contact set
//!   recomputes only the patch rows' $n_y \times n_y$ pivots and the twist pivot where the
//!   two sweeps meet. Exact (a direct solve, no iteration tolerance), equal to the sparse
//!   Cholesky to 4e-14 over 300 steps with a contact set changing every step.
//!   [`BeltSolver::Sparse`] keeps faer's sparse Cholesky as the reference: a change rewrites
//!   the diagonal values and redoes the numeric factorization on the stored symbolic
//!   structure. A low-rank Woodbury update would need as many solves as there are changed
//!   contact nodes (hundreds per step in 2-D), so the split belt's exact strips and the
//!   iteration across are the fast choice here.
//!
//! ## Domain ends: absorbing sponge
//!
//! The belt is [`DynamicsParams::domain_length`] long (default 1 m, centred on the patch)
//! with $w = 0$ beyond its ends, and the last [`DynamicsParams::sponge_length`] (default
//! 0.25 m) at each end carries extra mass-proportional damping $\sigma(x) M w_t$,
//! $\sigma = \sigma_{max} s^2$ rising from 0 to $\sigma_{max}$ over the sponge ($s$ the
//! normalised depth into it). A wave crossing the sponge and back at speed $c$ is attenuated
//! by $\exp(-\sigma_{max} L_{sp} / (3c))$; $\sigma_{max}$ is set from
//! [`DynamicsParams::sponge_attenuation_db`] (default 80 dB) with the free wave speed
//! $c = \sqrt{N_x/M}$, an upper bound of the group speed, so slower waves lose more. Tested:
//! a pulse launched from the patch centre returns with less than 1 % of the energy it
//! returns with on the same belt without the sponge (`tests/it/dynamics.rs`).
//!
//! ## Outputs
//!
//! [`DynamicsResult`]: the total contact force transmitted to the belt,
//! $F(t) = \sum_{\text{nodes}} \Delta x\ \Delta y\ \bigl(\frac{E^\ast}{D} w_r - K_c w\bigr)$
//! (N over the tyre width, $K_c$ the moving or linear contact stiffness; with a static
//! preload the sum of the belt's load and $p_s$, [`DynamicsResult::static_force`] the
//! latter's share), the displacement
//! at probe points (mean over the contact strips at the node nearest the probe), snapshots
//! of $w(x, y)$ and the one-third-octave spectrum of the force
//! (`profile_core::spectrum::third_octave(force, dt, 1.0)`, dB re 1 N).
//! The run starts from the static equilibrium of the first instant's loads (belt at rest),
//! so there is no start-up transient from a suddenly applied load.
//!
//! ## Verification (`tests/it/dynamics.rs`, figures measured)
//!
//! - Free vibration: a standing wave $\sin(m\pi x/L)$ with fixed ends on the 1-D belt
//!   (mode 3 on 0.5 m, 250 Hz, $\Delta t = \Delta x / 55$ m/s) runs at the frequency of
//!   $\omega^2 = (N k^2 + K_w)/M$ to 7.3e-3, 1.85e-3, 4.64e-4, 1.16e-4 (relative) on 50, 100,
//!   200, 400 intervals: the error falls by 3.96-4.00 per halving (second order, FD
//!   dispersion plus Newmark's period error); asserted < 2e-4 on the finest grid, ratios in
//!   [3.8, 4.2]. The simulated frequency equals the discrete prediction
//!   $(2/\Delta t)\arctan(\omega_h \Delta t / 2)$ to 1e-9. The 2-D mode
//!   $\sin(2\pi x/L)\cos(\pi y/W)$ with $N_y = 2\times10^4$ N/m: 1.08e-2, 2.73e-3, 6.85e-4.
//! - Static limit: a uniform pressure held 0.6 s with the default damping settles to the
//!   static FD solution of the same operator to 1.2e-10 of the peak, and that matches the
//!   closed form $w = p_0/K_w\ (1 - e^{-ga}\cosh gx)$, $g = \sqrt{K_w/N}$, to 3e-5
//!   ($w \approx p_0/K_w$ away from the ends).
//! - Energy: undamped, unforced, with a fixed $K_d$ patch: Newmark's energy drifts by
//!   3e-15 (relative) over 5000 steps; damped, it falls every step and the fall equals
//!   $\tfrac{\Delta t}{4}(\dot w_n + \dot w_{n+1})^T C (\dot w_n + \dot w_{n+1})$ to 1e-15.
//! - 2-D with identical tracks equals the 1-D belt (force, probes, every strip of the
//!   snapshot) to 1e-9 relative.
//! - Mean response: over whole passes of a periodic road the linear belt's time-mean force
//!   and displacement equal the static solution of the mean load $(E^\ast /D)\ g(w_s)$
//!   ($g$ the road's mean penetration at depth $w_s$) to 1.3e-9 and 8e-12.
//! - Solvers: the modal path, the block factor and the split belt each equal the sparse
//!   Cholesky to round-off (3.5e-14, 4.2e-14 and 8e-14 over hundreds of steps).
//! - Sponge: the energy a pulse from the patch centre sends back into the central 0.5 m
//!   within 40 ms is 1.3e-5 of the pulse energy with the sponge, 0.24 with rigid ends.
//!
//! ## Time step and the contact resonance
//!
//! The contact stiffness puts a resonance of the belt on the road at
//! $\sqrt{(K_d + K_w)/M}$ (about 2 kHz for $K_d = 1.5\times10^9$ N/m^3) or
//! $\sqrt{(E^\ast /D + K_w)/M}$ (3.2 kHz for the moving stiffness). At the default step of a
//! 1 mm road at 50 km/h ($\Delta t = 72\ \mu$s), $\omega\Delta t \approx 0.9$ to $1.4$ there:
//! stable, but Newmark's period error is then about 6 % to 13 %. A smaller
//! [`DynamicsParams::time_step`] (road resampled; `--dynamics-dt` on the command line)
//! resolves it better: a quarter of the default step brings $\omega\Delta t$ to 0.2-0.35 and
//! the period error to 0.4-1 %, for four times the steps (on the modal path about four times
//! the 0.46 s a second of rolling of the table below).
//!
//! ## Performance (measured)
//!
//! `cargo bench -p tyre-fd --bench belt_dynamics` (1 mm grid over 1 m, 14 strips: 14,014
//! unknowns; 50 km/h, $\Delta t = 72\ \mu$s, 13,889 steps a simulated second; one core,
//! faer sequential), all rows from one run on a quiet 2-core build machine (AMD EPYC at
//! 2.45 GHz, AVX2, 512 KB of second-level cache a core; load average 1.0 before, from the
//! build). Machines of the same kind differ: the previous build machine (a 2.0 GHz Xeon)
//! took 2.2 to 3 times as long on every row (the split belt's step 0.090 ms there, before
//! this version), and wall times on these virtual machines vary by up to two times from one
//! run to the next, so compare rows within the table, and instruction counts (callgrind)
//! across versions:
//!
//! | step | time per step | steps/s |
//! |---|---|---|
//! | floor of the sparse path: one pair of sparse triangular solves with the factor | 0.269 ms | 3,720 |
//! | linear 2-D step, sparse Cholesky (constant factor) | 0.378 ms | 2,645 |
//! | linear 2-D step, modal path (14 tridiagonal systems) | 0.0296 ms | 33,780 |
//! | moving-stiffness 2-D step, sparse Cholesky (numeric refactorization) | 2.01 ms | 497 |
//! | moving-stiffness 2-D step, block factor (patch rows refactored) | 0.499 ms | 2,002 |
//! | one block solve (two block sweeps, the block path's floor) | 0.213 ms | 4,690 |
//! | moving-stiffness 2-D step, split belt (the default; 7 sweeps a step) | 0.0316 ms | 31,680 |
//! | moving-stiffness 1-D step (1001 nodes), sparse Cholesky | 0.0763 ms | 13,110 |
//! | moving-stiffness 1-D step, block factor | 0.0366 ms | 27,300 |
//! | moving-stiffness 1-D step, split belt (the default; one sweep) | 0.0120 ms | 83,000 |
//! | linear 2-D, 1 s of rolling end to end (`run_dynamics`, 13,889 steps) | 0.458 s | 30,330 |
//! | linear 2-D, 0.1 s end to end, sparse path (1,388 steps) | 0.547 s | 2,538 |
//! | moving 2-D, 1 s of rolling end to end, split belt (13,889 steps) | 0.542 s | 25,640 |
//!
//! The end-to-end figures include the penetration of 14 tracks, the force and probe outputs
//! and the set-up (static start, factorization). The split belt's moving 2-D step is 16
//! times faster than the block factor's and 64 times faster than the sparse Cholesky's, and
//! costs 1.07 modal steps. It runs 2.3 times faster than real time (13,889 steps/s, 72
//! $\mu$s a step) on this machine, and 1 s of rolling on the moving 2-D belt takes 0.54 s end
//! to end. On the previous build machine the step took 90 $\mu$s (11,080 steps/s, 1.25 times
//! short of real time) before this version; the same bench binary of that version on this
//! machine, run alternately with this one's, took 41 to 47 $\mu$s against 37 to 42 $\mu$s.
//! Instruction counts of the split belt's step (`valgrind --tool=callgrind
//! --toggle-collect='*SplitBelt*step*'` on the bench binary, `--bench split_moving_2d_step
//! --profile-time 3`, divided by the steps it reports): 1.58 million a step before its passes
//! were written over vector registers, 0.556 million before Newmark's state was held as the
//! two combinations the right-hand side needs (the exterior's right-hand side fused with its
//! forward recurrence, the patch rows' state kept in the patch solve's layout, the
//! recurrences over rows of a compile-time register count, unrolled without index checks;
//! [`split`], "The state kept" and "In vector registers"), 0.264 million in the previous
//! version and 0.274 million now: the recurrences now carry the row just solved to the next
//! in registers instead of through its store and a load of it (the forwarding of a store to
//! a load adds some cycles to every link of a chain of dependent operations), and the
//! exterior's two sides run row for row side by side, two independent chains, for a few more
//! instructions of loop control and fewer cycles. After the table's run the exterior's update
//! coefficient $4Mc_0 + 2c_2D$ was formed on the fly from the row's damping and the modes'
//! $\beta K_0$ diagonal instead of read from an array as long as the exterior (the same
//! numbers bit for bit): one stream of 128 KB fewer from the third-level cache a step, for
//! 0.287 million instructions a step; six alternate runs of each bench binary on this
//! machine, in a noisy phase, gave 35.9 to 51.6 $\mu$s against 34.7 to 54.5 $\mu$s before,
//! the same within the noise. The modal step runs in the same register layout ([`modal`]:
//! 0.288 million instructions a step).
//!
//! Where the time went in the previous version (its 0.264 million instructions a step, by
//! the loops of the compiled step): about 34 % in the patch sweeps (7 red-black sweeps a
//! step, per colour one pass of the forward and one of the back recurrence along x over 99
//! rows of two registers, the coupling across and the corners), 36 % in the two O(n) passes
//! over the exterior's 902 rows of four registers (the right-hand side fused with the
//! forward recurrence, 15 %; the back recurrence fused with the update of $q$ and $y$,
//! 21 %), and the rest in the patch's right-hand side, predictor and update (about 7 %), the
//! load's and the moving stiffness's copies into the solve's layout and the displacement's
//! back (8 %), refactoring the strips' 1,386 pivots (3 %; the contact set changes every
//! step) and the interfaces' modal transforms. The sweeps' count is set by the coupling
//! across, $2\kappa N_y/\Delta y^2$ against the mass term $4M/\Delta t^2$ (contraction
//! bound 0.133 a sweep, the stopping test's rigorous bound; observed about 0.08 for Jacobi
//! and its square for red-black); each recurrence along x is a chain of dependent
//! multiply-adds through the row before, so the sweeps (two registers a row) are bounded by
//! latency more than by instructions, which is what carrying the row in registers shortens.
//! The exterior's state and pivots (four arrays of 1001 rows of 16 values, 512 KB, five
//! before the update coefficient was formed on the fly) and the patch's arrays (about 190
//! KB) exceed the second-level cache, so the exterior's two passes also wait on the
//! third-level cache, which the machine's other tenants share: the step's time varies with
//! their load (31.6 to 52 $\mu$s for one bench binary, run at different times).
//!
//! `tyre-contact rolling --dynamics 2d --duration 1 --json` (13,889 belt steps after 5
//! settling runs of one pass, and the force pass, on the embedded default; release binary,
//! `/usr/bin/time`, twice) takes 1.8 and 2.2 s on this machine (user time 2.3 and 2.9 s:
//! the static start and the force pass use both cores). Its output is the previous
//! version's byte for byte (`--duration 0.05 --json`: the same md5): the recurrences carry
//! the same numbers, only where they are held changed.

pub mod belt;
pub mod block;
mod lanes;
pub mod modal;
pub mod split;

use std::sync::atomic::{AtomicBool, Ordering};

use contact_mech::TyreParams;
use profile_core::spectrum::{Band, third_octave};
use serde::{Deserialize, Serialize};

use crate::error::FdError;
use crate::error::{POSITIVE_FINITE, positive_finite};
use crate::penetration::penetration;
use crate::static_patch::interpolate_uniform;
use belt::{Belt, BeltGrid, BeltPhysics};
use modal::ModalBelt;
use split::SplitBelt;

/// Which belt equation to integrate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DynamicsVariant {
    /// Eq. 23: 1-D belt of unit width with the moving contact stiffness, track 0.
    OneD,
    /// Eq. 24a/24b with the moving contact stiffness of eq. 23 on every strip.
    TwoD,
    /// Eq. 24a as printed: 2-D, the steady K_d(x) in place of the moving stiffness.
    Linear,
}

/// How the linear system of each time step is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BeltSolver {
    /// The modal path where it applies (the linear variant without margin strips), the
    /// block factorization everywhere else (default).
    #[default]
    Auto,
    /// faer sparse Cholesky of the whole belt ([`belt::Belt::new`]), every variant: the
    /// reference the others are tested against.
    Sparse,
    /// Twisted block-tridiagonal factorization ([`block::BlockFactor`]), every variant: a
    /// change of the moving stiffness refactors only the patch rows.
    Block,
    /// Cosine modes across and tridiagonal solves along ([`modal::ModalBelt`]): the linear
    /// variant with `margin_strips = 0` only (elsewhere a typed error).
    Modal,
    /// The belt split at the patch ([`split::SplitBelt`]), every variant: the free belt
    /// outside the patch rows in cosine modes, eliminated exactly, the patch rows by strips,
    /// iterated across to round-off.
    Split,
}

/// Where the axle stands during a run (module doc, "The axle settles under its load").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axle {
    /// The axle carries the wheel load: a uniform approach of the road towards the rim,
    /// constant over the run, is found so that the time mean of the contact force over the
    /// run (at most one whole pass) is the load the static pressure carries (default; needs
    /// a static pressure, [`DynamicsInput::static_pressure`]).
    #[default]
    Settled,
    /// The axle held at the static approach ([`DynamicsInput::approach`] added): the first
    /// reading, whose mean force falls short of the load under the moving stiffness.
    Held,
}

/// Numerical and damping parameters of the belt dynamics (the tyre itself is
/// [`TyreParams`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DynamicsParams {
    /// Belt length simulated, centred on the patch (m). Default 1.
    pub domain_length: f64,
    /// Length of the absorbing sponge at each end (m). Default 0.25.
    pub sponge_length: f64,
    /// Round-trip attenuation of the sponge at the free wave speed (dB). Default 80.
    pub sponge_attenuation_db: f64,
    /// Rayleigh modal damping ratio zeta_0 at both band ends. Default 0.03.
    pub damping_ratio: f64,
    /// Frequencies (Hz) where the damping ratio is zeta_0. Default [200, 2000].
    pub damping_band_hz: [f64; 2],
    /// Free cells of width D beyond the contact strips on each side (2-D). Default 0.
    pub margin_strips: usize,
    /// Time step (s); `None` = one road sample per step, dx / c_r (default).
    pub time_step: Option<f64>,
    /// Linear solver of a step. Default [`BeltSolver::Auto`].
    pub solver: BeltSolver,
    /// Budget of time steps times tracks ([`crate::limits::DEFAULT_MAX_STEPS`]).
    pub max_steps: u64,
    /// Where the axle stands. Default [`Axle::Settled`].
    pub axle: Axle,
    /// Settled axle: the relative tolerance on the mean contact force over the load it must
    /// carry. Default 1e-4.
    pub settle_tolerance: f64,
    /// Settled axle: the most runs spent on finding the approach. Default 8.
    pub settle_max_rounds: usize,
}

impl Default for DynamicsParams {
    fn default() -> Self {
        Self {
            domain_length: 1.0,
            sponge_length: 0.25,
            sponge_attenuation_db: 80.0,
            damping_ratio: 0.03,
            damping_band_hz: [200.0, 2000.0],
            margin_strips: 0,
            time_step: None,
            solver: BeltSolver::Auto,
            max_steps: crate::limits::DEFAULT_MAX_STEPS,
            axle: Axle::Settled,
            settle_tolerance: 1e-4,
            settle_max_rounds: 8,
        }
    }
}

impl DynamicsParams {
    /// Rayleigh coefficients `(alpha, beta)` giving `damping_ratio` at both band ends.
    pub fn rayleigh(&self) -> (f64, f64) {
        let w1 = 2.0 * std::f64::consts::PI * self.damping_band_hz[0];
        let w2 = 2.0 * std::f64::consts::PI * self.damping_band_hz[1];
        let z = self.damping_ratio;
        (2.0 * z * w1 * w2 / (w1 + w2), 2.0 * z / (w1 + w2))
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), FdError> {
        let positive = [
            ("domain_length", self.domain_length),
            ("damping_band_hz[0]", self.damping_band_hz[0]),
            ("damping_band_hz[1]", self.damping_band_hz[1]),
            ("settle_tolerance", self.settle_tolerance),
        ];
        for (name, value) in positive {
            positive_finite(name, value, POSITIVE_FINITE)?;
        }
        let non_negative = [
            ("sponge_length", self.sponge_length),
            ("sponge_attenuation_db", self.sponge_attenuation_db),
            ("damping_ratio", self.damping_ratio),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(FdError::InvalidParameter {
                    name,
                    value,
                    reason: "must be non-negative and finite",
                });
            }
        }
        if self.damping_band_hz[1] <= self.damping_band_hz[0] {
            return Err(FdError::InvalidParameter {
                name: "damping_band_hz[1]",
                value: self.damping_band_hz[1],
                reason: "must exceed damping_band_hz[0]",
            });
        }
        if 2.0 * self.sponge_length >= self.domain_length {
            return Err(FdError::InvalidParameter {
                name: "sponge_length",
                value: self.sponge_length,
                reason: "the two sponges must leave part of the domain free",
            });
        }
        if self.settle_max_rounds == 0 {
            return Err(FdError::InvalidParameter {
                name: "settle_max_rounds",
                value: 0.0,
                reason: "at least one run is needed",
            });
        }
        if let Some(dt) = self.time_step {
            positive_finite("time_step", dt, POSITIVE_FINITE)?;
        }
        Ok(())
    }
}

/// One track read by one strip: its short-wavelength profile w_NL (m, <= 0 below the peak
/// tips, on the road spacing) and the road sample under the patch centre (x = 0) at t = 0.
#[derive(Debug, Clone, Copy)]
pub struct Track<'a> {
    /// Short-wavelength profile w_NL (m).
    pub w_nl: &'a [f64],
    /// Road sample under the patch centre x = 0 at t = 0 (the shift x_q of eq. 24b, in
    /// samples); the profile wraps around.
    pub start: usize,
}

/// What drives the belt: the tracks, the static solution and the run.
#[derive(Debug, Clone)]
pub struct DynamicsInput<'a> {
    /// Tracks, one per strip across (the 1-D belt reads track 0).
    pub tracks: Vec<Track<'a>>,
    /// Road sample spacing (m); the belt grid along x uses it.
    pub road_dx: f64,
    /// Rolling speed c_r (m/s).
    pub speed: f64,
    /// Static solution grid x (m, ascending, uniform, patch centre at 0).
    pub static_x: &'a [f64],
    /// Static envelope w_s(x) on `static_x` (m; <= 0 means out of contact).
    pub static_envelope: &'a [f64],
    /// Steady dynamic contact stiffness K_d(x) on `static_x` (N/m^3), for the linear variant.
    pub k_dynamic: &'a [f64],
    /// Static pressure p_s(x) on `static_x` (Pa), the pressure the static belt carries: the
    /// belt then moves about its static position under the contact pressure less p_s
    /// (module doc, "Static preload"). Empty: the printed eq. 23, the belt starting flat and
    /// unloaded.
    pub static_pressure: &'a [f64],
    /// Approach of the road towards the rim beyond the static one (m, uniform over the
    /// static patch): the static envelope the penetration reads is `w_s(x) + approach` on
    /// the patch nodes. 0 in [`DynamicsInput::from_tracks`]; with [`Axle::Settled`] the run
    /// starts its search from it.
    pub approach: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// Probe positions (m from the patch centre).
    pub probes: Vec<f64>,
    /// Snapshot times (s).
    pub snapshots: Vec<f64>,
}

impl<'a> DynamicsInput<'a> {
    /// The input of a run on `tracks` (each track its profile's `w_NL` and its shift) under the
    /// static solution `statics` (x, static envelope, K_d), at `speed` (m/s) for `duration`
    /// (s), with no probe and no snapshot.
    pub fn from_tracks(
        tracks: &'a crate::tracks::Tracks,
        statics: &'a crate::static_patch::StaticSolution,
        speed: f64,
        duration: f64,
    ) -> Self {
        Self {
            tracks: tracks
                .profile_of
                .iter()
                .zip(&tracks.shifts)
                .map(|(&p, &s)| Track {
                    w_nl: &tracks.w_nl[p],
                    start: s,
                })
                .collect(),
            road_dx: tracks.dx,
            speed,
            static_x: &statics.x,
            static_envelope: &statics.static_envelope,
            k_dynamic: &statics.k_dynamic,
            static_pressure: &statics.pressure,
            approach: 0.0,
            duration,
            probes: Vec::new(),
            snapshots: Vec::new(),
        }
    }
}

/// The belt displacement w(x, y) at one instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// Time of the step taken (s), the first step at or after the time asked for.
    pub time: f64,
    /// Displacement (m), `w[i * ny + j]` for x node `i` and y cell `j`.
    pub w: Vec<f64>,
}

/// Time series and snapshots of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicsResult {
    /// Variant run.
    pub variant: DynamicsVariant,
    /// Time step (s); sample `n` of the series is at `(n + 1) dt`.
    pub dt: f64,
    /// Belt x nodes (m).
    pub x: Vec<f64>,
    /// Belt y cell centres (m, 0 at the belt centre line).
    pub y: Vec<f64>,
    /// Total contact force transmitted to the belt, over the tyre width (N), per step.
    pub force: Vec<f64>,
    /// The force the static pressure carries on the belt grid, `sum dx dy p_s` (N); 0
    /// without a static pressure. The time mean of `force` over a whole pass equals it
    /// when the road law is the one the force pass implies (module doc).
    pub static_force: f64,
    /// Probe positions used (m, the nodes nearest to those asked for).
    pub probe_x: Vec<f64>,
    /// Displacement at each probe (m), `displacement_probe[p][n]`.
    pub displacement_probe: Vec<Vec<f64>>,
    /// Snapshots of w(x, y).
    pub snapshots: Vec<Snapshot>,
    /// One-third-octave spectrum of the force (centres and edges in Hz, levels in dB re 1 N).
    pub third_octave: Vec<Band>,
    /// Steps done.
    pub steps: usize,
    /// False when the run was cancelled before `duration`.
    pub completed: bool,
    /// Numeric factorizations done (1 for the linear variant; a block refactorization counts
    /// one).
    pub factorizations: usize,
    /// The solver that ran ([`BeltSolver::Sparse`], [`BeltSolver::Block`] or
    /// [`BeltSolver::Modal`]).
    pub solver: BeltSolver,
    /// Where the axle stood: [`Axle::Held`] also when a settled axle was asked for without
    /// a static pressure (the printed form carries no load to settle under).
    pub axle: Axle,
    /// The approach of the road towards the rim beyond the static one that the run used (m).
    pub approach: f64,
    /// Runs spent on the approach (1 with a held axle).
    pub settle_rounds: usize,
    /// Whether the mean contact force reached the load within
    /// [`DynamicsParams::settle_tolerance`] (true with a held axle).
    pub settle_converged: bool,
}

impl DynamicsResult {
    /// Mean of the total contact force and the RMS of its fluctuation about the mean (N).
    pub fn mean_rms(&self) -> (f64, f64) {
        crate::forces::mean_rms(&self.force)
    }
}

/// The cells under the patch and their contact stiffness at one step: rows `i0..i1` of
/// `ny` cells across, the `nq` tracks from cell `margin`.
struct PatchCells<'a> {
    i0: usize,
    i1: usize,
    ny: usize,
    nq: usize,
    margin: usize,
    /// The moving contact stiffness of eq. 23 on each node (zero off contact).
    kc_var: &'a [f64],
    /// The steady stiffness `K_d(x)` of the linear variant on each node.
    kc_fixed: Option<&'a [f64]>,
    /// `K_d(x)` of each row (the modal path: the same on every cell of a row).
    kd_x: &'a [f64],
    /// Whether the contact stiffness moves with the contacts.
    moving: bool,
}

impl PatchCells<'_> {
    /// The contact force over the patch per cell area, node by node: the load less the
    /// contact stiffness times the displacement `u`, which starts at node `u_first`.
    fn force(&self, load: &[f64], u: &[f64], u_first: usize) -> f64 {
        let mut f = 0.0;
        for i in self.i0..self.i1 {
            for q in 0..self.nq {
                let k = i * self.ny + q + self.margin;
                let kc = self.kc_var[k] + self.kc_fixed.map_or(0.0, |f| f[k]);
                f += load[k] - kc * u[k - u_first];
            }
        }
        f
    }
}

/// The belt a run steps: the general one (sparse or block factor) or the modal fast path.
trait StepSolver {
    /// One time step under the loads `load` (per area, every node).
    fn step(&mut self, load: &[f64], c: &PatchCells<'_>) -> Result<(), FdError>;
    /// The contact force over the patch per cell area: the load less the contact stiffness
    /// times the belt displacement.
    fn contact_force(&self, load: &[f64], c: &PatchCells<'_>) -> f64;
    /// The mean belt displacement across the tracks of row `i`.
    fn probe(&self, i: usize, c: &PatchCells<'_>) -> f64;
    /// The whole displacement field.
    fn full(&self) -> Vec<f64>;
    /// Factorizations of the belt matrix so far.
    fn factorizations(&self) -> usize;
}

impl StepSolver for Belt {
    fn step(&mut self, load: &[f64], c: &PatchCells<'_>) -> Result<(), FdError> {
        Belt::step(self, load, c.moving.then_some(c.kc_var))
    }

    fn contact_force(&self, load: &[f64], c: &PatchCells<'_>) -> f64 {
        c.force(load, self.displacement(), 0)
    }

    fn probe(&self, i: usize, c: &PatchCells<'_>) -> f64 {
        let start = i * c.ny + c.margin;
        self.displacement()[start..start + c.nq].iter().sum::<f64>() / c.nq as f64
    }

    fn full(&self) -> Vec<f64> {
        self.displacement().to_vec()
    }

    fn factorizations(&self) -> usize {
        self.refactorizations()
    }
}

impl StepSolver for ModalBelt {
    fn step(&mut self, load: &[f64], c: &PatchCells<'_>) -> Result<(), FdError> {
        ModalBelt::step(self, &load[c.i0 * c.ny..c.i1 * c.ny], c.i0)
    }

    fn contact_force(&self, load: &[f64], c: &PatchCells<'_>) -> f64 {
        // K_d is the same on every cell of a row: sum the row, not every node.
        let mut f = load[c.i0 * c.ny..c.i1 * c.ny].iter().sum::<f64>();
        for i in c.i0..c.i1 {
            f -= c.kd_x[i] * self.row_sum(i);
        }
        f
    }

    fn probe(&self, i: usize, c: &PatchCells<'_>) -> f64 {
        self.row_sum(i) / c.ny as f64
    }

    fn full(&self) -> Vec<f64> {
        self.displacement()
    }

    fn factorizations(&self) -> usize {
        1
    }
}

impl StepSolver for SplitBelt {
    fn step(&mut self, load: &[f64], c: &PatchCells<'_>) -> Result<(), FdError> {
        let patch = c.i0 * c.ny..c.i1 * c.ny;
        SplitBelt::step(
            self,
            &load[patch.clone()],
            c.moving.then(|| &c.kc_var[patch]),
        )
    }

    fn contact_force(&self, load: &[f64], c: &PatchCells<'_>) -> f64 {
        // the split belt's patch rows are the run's patch rows
        c.force(load, self.patch_displacement(), c.i0 * c.ny)
    }

    fn probe(&self, i: usize, c: &PatchCells<'_>) -> f64 {
        if c.margin == 0 {
            return self.row_sum(i) / c.nq as f64;
        }
        let mut row = vec![0.0; c.ny];
        self.displacement_row(i, &mut row);
        row[c.margin..c.margin + c.nq].iter().sum::<f64>() / c.nq as f64
    }

    fn full(&self) -> Vec<f64> {
        self.displacement()
    }

    fn factorizations(&self) -> usize {
        self.refactorizations()
    }
}

/// Road value at fractional sample position `s` (wrapping), linear interpolation.
fn road_at(w_nl: &[f64], s: f64) -> f64 {
    let n = w_nl.len();
    let i = s.floor();
    let f = s - i;
    let i0 = (i as usize) % n;
    let i1 = (i0 + 1) % n;
    w_nl[i0] * (1.0 - f) + w_nl[i1] * f
}

impl BeltPhysics {
    /// The belt of `tyre` with the Rayleigh damping and the end sponges of `params` on the
    /// belt x nodes `x` (m, patch centre at 0).
    pub fn of(tyre: &TyreParams, params: &DynamicsParams, x: &[f64]) -> Self {
        let (alpha, beta) = params.rayleigh();
        Self {
            mass_per_area: tyre.mass_per_area,
            tension_x: tyre.tension,
            tension_y: tyre.tension_y,
            sidewall_stiffness: tyre.sidewall_stiffness,
            alpha,
            beta,
            sponge: sponge_profile(x, params, tyre.wave_speed()),
        }
    }
}

/// Sponge damping sigma(x) (1/s) at belt nodes `x` (m, patch centre at 0): zero inside
/// `|x| <= domain_length/2 - sponge_length`, then `sigma_max s^2` with `s` the normalised
/// depth into the sponge, `sigma_max = 3 c A / L_sp` for the round-trip attenuation `A`
/// (nepers, from `sponge_attenuation_db`) at wave speed `c` (m/s).
pub fn sponge_profile(x: &[f64], params: &DynamicsParams, wave_speed: f64) -> Vec<f64> {
    let half = params.domain_length / 2.0 - params.sponge_length;
    if params.sponge_length <= 0.0 {
        return vec![0.0; x.len()];
    }
    let nepers = params.sponge_attenuation_db * std::f64::consts::LN_10 / 20.0;
    let sigma_max = 3.0 * wave_speed * nepers / params.sponge_length;
    x.iter()
        .map(|&xi| {
            let depth = xi.abs() - half;
            if depth > 0.0 {
                sigma_max * (depth / params.sponge_length).min(1.0).powi(2)
            } else {
                0.0
            }
        })
        .collect()
}

/// Integrates the belt under the moving contact forces (see the module docs).
///
/// With [`Axle::Settled`] (the default) and a static pressure the run is repeated at
/// approaches found by a secant iteration until the mean contact force over the run (over
/// one whole pass of the longest track if the run is longer; the run itself then follows at
/// the approach found) is the load the static pressure carries, to
/// [`DynamicsParams::settle_tolerance`]; [`DynamicsResult::approach`] is the approach used.
///
/// `cancel` is polled every step: when set, the run stops and returns what it has, with
/// `completed = false`. `progress(done, total)` is called every 64 steps and at the end of
/// every run.
pub fn run_dynamics(
    variant: DynamicsVariant,
    tyre: &TyreParams,
    params: &DynamicsParams,
    input: &DynamicsInput<'_>,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<DynamicsResult, FdError> {
    if params.axle == Axle::Held || input.static_pressure.is_empty() {
        let (mut r, _) = run_once(variant, tyre, params, input, false, cancel, progress)?;
        r.axle = Axle::Held;
        return Ok(r);
    }
    if !input.approach.is_finite() {
        return Err(FdError::InvalidParameter {
            name: "approach",
            value: input.approach,
            reason: "must be finite",
        });
    }
    // The approach that carries the load over a whole pass: every patch node then meets
    // every road sample once, so a longer run repeats what the pass holds.
    let dt = params.time_step.unwrap_or(input.road_dx / input.speed);
    let samples = input.tracks.iter().map(|t| t.w_nl.len()).max().unwrap_or(0);
    let pass = samples as f64 * input.road_dx / input.speed;
    let whole = input.duration <= pass + dt;
    let window = DynamicsInput {
        duration: if whole {
            input.duration
        } else {
            pass + 0.5 * dt
        },
        ..input.clone()
    };
    let mean = |r: &DynamicsResult| r.force.iter().sum::<f64>() / r.force.len().max(1) as f64;
    let (mut last, slope) = run_once(variant, tyre, params, &window, true, cancel, progress)?;
    let target = last.static_force;
    let tolerance = params.settle_tolerance * target.abs();
    let (mut a0, mut f0) = (input.approach, mean(&last));
    let mut k = slope;
    let mut rounds = 1;
    while last.completed && (f0 - target).abs() > tolerance && rounds < params.settle_max_rounds {
        if !(k.is_finite() && k > 0.0) {
            break;
        }
        let a1 = a0 + (target - f0) / k;
        let trial = DynamicsInput {
            approach: a1,
            ..window.clone()
        };
        let (r1, _) = run_once(variant, tyre, params, &trial, false, cancel, progress)?;
        rounds += 1;
        let f1 = mean(&r1);
        let secant = (f1 - f0) / (a1 - a0);
        if secant.is_finite() && secant > 0.0 {
            k = secant;
        }
        (a0, f0, last) = (a1, f1, r1);
    }
    let converged = last.completed && (f0 - target).abs() <= tolerance;
    let mut out = if whole || !last.completed {
        last
    } else {
        let run = DynamicsInput {
            approach: a0,
            ..input.clone()
        };
        run_once(variant, tyre, params, &run, false, cancel, progress)?.0
    };
    out.axle = Axle::Settled;
    out.approach = a0;
    out.settle_rounds = rounds;
    out.settle_converged = converged;
    Ok(out)
}

/// One run at the approach of `input` (see [`run_dynamics`]); with `want_slope` also the
/// derivative of the contact force by the approach at the first instant, from the static
/// belt under the first instant's contact set (0 otherwise).
fn run_once(
    variant: DynamicsVariant,
    tyre: &TyreParams,
    params: &DynamicsParams,
    input: &DynamicsInput<'_>,
    want_slope: bool,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(DynamicsResult, f64), FdError> {
    tyre.validate()?;
    params.validate()?;
    validate_input(variant, input)?;
    let belt = BeltSetup::new(variant, tyre, params, input)?;
    let mut loads = LoadField::new(&belt, input)?;
    let solver_used = choose_solver(params.solver, variant, belt.margin)?;
    // Start from the static equilibrium of the loads at t = 0.
    loads.fill(&belt, 0);
    let kc_total0: Vec<f64> = (0..belt.grid.len())
        .map(|k| loads.kc_var[k] + belt.kc_fixed.as_ref().map_or(0.0, |f| f[k]))
        .collect();
    let u0 = belt::static_displacement(&belt.grid, &belt.phys, &kc_total0, &loads.load)?;
    let slope = if want_slope {
        approach_slope(&belt, &loads, &kc_total0)?
    } else {
        0.0
    };
    let kd_x: Vec<f64> = kc_total0.iter().step_by(belt.grid.ny).copied().collect();
    let (mut solver, solver_used) = start_solver(&belt, &loads, solver_used, &u0, &kd_x)?;
    let series = time_loop(
        &belt,
        &mut loads,
        solver.as_mut(),
        &kd_x,
        input,
        cancel,
        progress,
    )?;

    let third_octave = third_octave(&series.force, belt.dt, 1.0);
    let (nx, dx) = (belt.grid.nx, belt.grid.dx);
    Ok((
        DynamicsResult {
            variant,
            dt: belt.dt,
            x: belt.x,
            y: belt.y,
            force: series.force,
            static_force: loads.static_force,
            probe_x: series
                .probe_nodes
                .iter()
                .map(|&i| (i as f64 - (nx / 2) as f64) * dx)
                .collect(),
            displacement_probe: series.probes,
            snapshots: series.snapshots,
            third_octave,
            steps: series.steps,
            completed: series.completed,
            factorizations: solver.factorizations(),
            solver: solver_used,
            axle: Axle::Held,
            approach: input.approach,
            settle_rounds: 1,
            settle_converged: true,
        },
        slope,
    ))
}

/// The run's inputs checked before anything is sized from them: positive spacing, speed and
/// duration, at least one track of at least two finite samples, and the static solution's
/// arrays one value per static x node and finite.
fn validate_input(variant: DynamicsVariant, input: &DynamicsInput<'_>) -> Result<(), FdError> {
    for (name, value) in [
        ("road_dx", input.road_dx),
        ("speed", input.speed),
        ("duration", input.duration),
    ] {
        positive_finite(name, value, POSITIVE_FINITE)?;
    }
    if input.tracks.is_empty() {
        return Err(FdError::InvalidParameter {
            name: "tracks",
            value: 0.0,
            reason: "at least one track is needed",
        });
    }
    let sx = input.static_x;
    if sx.len() < 2 || input.static_envelope.len() != sx.len() {
        return Err(FdError::InvalidParameter {
            name: "static_envelope",
            value: input.static_envelope.len() as f64,
            reason: "needs at least 2 values, one per static x node",
        });
    }
    if variant == DynamicsVariant::Linear && input.k_dynamic.len() != sx.len() {
        return Err(FdError::InvalidParameter {
            name: "k_dynamic",
            value: input.k_dynamic.len() as f64,
            reason: "needs one value per static x node",
        });
    }
    if !input.static_pressure.is_empty() && input.static_pressure.len() != sx.len() {
        return Err(FdError::InvalidParameter {
            name: "static_pressure",
            value: input.static_pressure.len() as f64,
            reason: "needs one value per static x node, or none",
        });
    }
    for (what, s) in [
        ("static x", sx),
        ("static envelope", input.static_envelope),
        ("k_dynamic", input.k_dynamic),
        ("static pressure", input.static_pressure),
    ] {
        if let Some(index) = s.iter().position(|v| !v.is_finite()) {
            return Err(FdError::NonFinite { what, index });
        }
    }
    for (q, t) in input.tracks.iter().enumerate() {
        if t.w_nl.len() < 2 {
            return Err(FdError::TrackTooShort {
                track: q,
                samples: t.w_nl.len(),
                needed: 2,
                reason: "a track needs road samples",
            });
        }
        if let Some(index) = t.w_nl.iter().position(|v| !v.is_finite()) {
            return Err(FdError::NonFinite {
                what: "track profile w_NL",
                index,
            });
        }
    }
    Ok(())
}

/// The belt of a run: its grid, time step, physics and the static contact patch on it.
struct BeltSetup {
    grid: BeltGrid,
    /// Belt x nodes (m, patch centre at node `nx / 2`).
    x: Vec<f64>,
    /// Belt y cell centres (m).
    y: Vec<f64>,
    /// Contact strips across (1 for the 1-D belt).
    nq: usize,
    /// Free cells either side of the contact strips.
    margin: usize,
    dt: f64,
    /// Time steps to run.
    n_steps: usize,
    /// The static envelope w_s on the belt x nodes (m).
    ws: Vec<f64>,
    /// Rows of the static patch: `i0..i1`, where `ws > 0`.
    i0: usize,
    i1: usize,
    phys: BeltPhysics,
    /// The moving contact stiffness of eq. 23, E*/D per area on a cell in contact.
    kd_e: f64,
    /// The steady `K_d(x)` of the linear variant on every node (None for a moving stiffness).
    kc_fixed: Option<Vec<f64>>,
    /// Road samples the road moves per step.
    shift: f64,
}

impl BeltSetup {
    fn new(
        variant: DynamicsVariant,
        tyre: &TyreParams,
        params: &DynamicsParams,
        input: &DynamicsInput<'_>,
    ) -> Result<Self, FdError> {
        let dx = input.road_dx;
        // Grid, its size checked before anything is allocated.
        let nodes_across = match variant {
            DynamicsVariant::OneD => 1,
            _ => input.tracks.len() + 2 * params.margin_strips,
        };
        let nodes_along = (params.domain_length / dx).round().max(3.0);
        crate::limits::check_count(
            "belt dynamics nodes",
            nodes_along * nodes_across as f64,
            crate::limits::MAX_BELT_NODES,
            "use a coarser --dynamics-dx or a shorter belt domain",
        )?;
        let dt = params.time_step.unwrap_or(dx / input.speed);
        let n_steps = crate::limits::check_steps(
            (input.duration / dt).floor(),
            nodes_across.min(input.tracks.len()),
            params.max_steps,
        )?;
        crate::limits::check_count(
            "belt dynamics node updates (time steps x nodes)",
            n_steps as f64 * nodes_along * nodes_across as f64,
            crate::limits::MAX_NODE_STEPS,
            "shorten --duration, use a coarser --dynamics-dx or a longer --dynamics-dt",
        )?;
        let nx = ((params.domain_length / dx).round() as usize).max(3) | 1;
        let x: Vec<f64> = (0..nx).map(|i| (i as f64 - (nx / 2) as f64) * dx).collect();
        let d = tyre.strip_width;
        let (nq, margin, dy) = match variant {
            DynamicsVariant::OneD => (1, 0, tyre.width),
            _ => (input.tracks.len(), params.margin_strips, d),
        };
        let ny = nq + 2 * margin;
        let y: Vec<f64> = (0..ny)
            .map(|j| (j as f64 + 0.5 - ny as f64 / 2.0) * dy)
            .collect();
        let grid = BeltGrid { nx, ny, dx, dy };

        let (ws, i0, i1) = static_patch_rows(&x, params, input)?;
        let phys = BeltPhysics::of(tyre, params, &x);
        if n_steps == 0 {
            return Err(FdError::InvalidParameter {
                name: "duration",
                value: input.duration,
                reason: "shorter than one time step",
            });
        }
        let kc_fixed = (variant == DynamicsVariant::Linear).then(|| {
            let mut k = vec![0.0; grid.len()];
            for i in i0..i1 {
                let kd = interpolate_uniform(input.static_x, input.k_dynamic, x[i]);
                for q in 0..nq {
                    k[i * ny + q + margin] = kd;
                }
            }
            k
        });
        Ok(Self {
            grid,
            x,
            y,
            nq,
            margin,
            dt,
            n_steps,
            ws,
            i0,
            i1,
            phys,
            kd_e: tyre.e_star() / d,
            kc_fixed,
            shift: input.speed * dt / dx,
        })
    }

    /// Whether the contact stiffness moves with the contacts (all but the linear variant).
    fn moving(&self) -> bool {
        self.kc_fixed.is_none()
    }

    /// Belt node of strip `q` (0-based over the contact strips) on row `i`.
    fn node(&self, i: usize, q: usize) -> usize {
        i * self.grid.ny + q + self.margin
    }
}

/// The static envelope on the belt nodes `x` and the rows `i0..i1` where it is positive,
/// which must stay clear of the end sponges.
fn static_patch_rows(
    x: &[f64],
    params: &DynamicsParams,
    input: &DynamicsInput<'_>,
) -> Result<(Vec<f64>, usize, usize), FdError> {
    let ws: Vec<f64> = x
        .iter()
        .map(|&xi| interpolate_uniform(input.static_x, input.static_envelope, xi))
        .collect();
    let first = ws.iter().position(|&w| w > 0.0);
    let last = ws.iter().rposition(|&w| w > 0.0);
    let (i0, i1) = match (first, last) {
        (Some(a), Some(b)) => (a, b + 1),
        _ => {
            return Err(FdError::InvalidParameter {
                name: "static_envelope",
                value: 0.0,
                reason: "no positive value on the belt grid: no contact patch",
            });
        }
    };
    let half = params.domain_length / 2.0 - params.sponge_length;
    if x[i0].abs() >= half || x[i1 - 1].abs() >= half {
        return Err(FdError::InvalidParameter {
            name: "domain_length",
            value: params.domain_length,
            reason: "the contact patch reaches into the end sponges: lengthen the domain",
        });
    }
    Ok((ws, i0, i1))
}

/// The load field of eq. 23 on the belt at each step: the penetration of every track under
/// the patch rows, the load per area less the static preload, and the moving contact
/// stiffness.
struct LoadField<'a> {
    tracks: &'a [Track<'a>],
    /// Road sample under belt node 0 at t = 0, per track (node nx/2 is the patch centre).
    node0: Vec<usize>,
    /// The static envelope plus the approach on the patch rows (m).
    ws_patch: Vec<f64>,
    /// The static pressure p_s on the patch rows (Pa; zeros for the printed form).
    ps_patch: Vec<f64>,
    /// The share of the static preload in every step's contact force (N).
    static_force: f64,
    /// Penetration of one track on the patch rows (scratch).
    wr: Vec<f64>,
    /// Load per area on every node.
    load: Vec<f64>,
    /// Moving contact stiffness on every node (zero off contact and for the linear variant).
    kc_var: Vec<f64>,
}

impl<'a> LoadField<'a> {
    fn new(belt: &BeltSetup, input: &'a DynamicsInput<'a>) -> Result<Self, FdError> {
        // The road's approach towards the rim beyond the static one, uniform over the patch.
        if !input.approach.is_finite() {
            return Err(FdError::InvalidParameter {
                name: "approach",
                value: input.approach,
                reason: "must be finite",
            });
        }
        let (i0, i1) = (belt.i0, belt.i1);
        let np = i1 - i0;
        let ws_patch: Vec<f64> = belt.ws[i0..i1].iter().map(|w| w + input.approach).collect();
        // The static preload on the patch rows: the belt moves about its static position, so
        // its load is the contact pressure less the static pressure the static belt carries.
        let ps_patch: Vec<f64> = if input.static_pressure.is_empty() {
            vec![0.0; np]
        } else {
            belt.x[i0..i1]
                .iter()
                .map(|&xi| interpolate_uniform(input.static_x, input.static_pressure, xi).max(0.0))
                .collect()
        };
        // contact force = belt load + preload: the preload's share of every step's force
        let static_force = ps_patch.iter().sum::<f64>() * belt.nq as f64 * belt.grid.cell_area();
        let nx = belt.grid.nx;
        let node0 = input
            .tracks
            .iter()
            .map(|t| {
                let len = t.w_nl.len();
                (t.start % len + len - (nx / 2) % len) % len
            })
            .collect();
        let n = belt.grid.len();
        Ok(Self {
            tracks: &input.tracks,
            node0,
            ws_patch,
            ps_patch,
            static_force,
            wr: vec![0.0; np],
            load: vec![0.0; n],
            kc_var: vec![0.0; n],
        })
    }

    /// The loads at step `step` (time `step * dt`).
    fn fill(&mut self, belt: &BeltSetup, step: usize) {
        let integer_shift = (belt.shift - 1.0).abs() < 1e-9;
        let moving = belt.moving();
        for q in 0..belt.nq {
            let t = &self.tracks[q];
            if integer_shift {
                penetration(
                    t.w_nl,
                    self.node0[q] + step + belt.i0,
                    &self.ws_patch,
                    &mut self.wr,
                );
            } else {
                let base = self.node0[q] as f64 + step as f64 * belt.shift + belt.i0 as f64;
                for (k, o) in self.wr.iter_mut().enumerate() {
                    *o = (road_at(t.w_nl, base + k as f64) + self.ws_patch[k]).max(0.0);
                }
            }
            for (k, &r) in self.wr.iter().enumerate() {
                let node = belt.node(belt.i0 + k, q);
                // eq. 23: the contact load (E*/D) w_r, less the static pressure the belt
                // already carries (module doc, "Static preload")
                self.load[node] = belt.kd_e * r - self.ps_patch[k];
                if moving {
                    self.kc_var[node] = if r > 0.0 { belt.kd_e } else { 0.0 };
                }
            }
        }
    }

    /// The patch cells and their contact stiffness as the loads stand.
    fn cells<'s>(&'s self, belt: &'s BeltSetup, kd_x: &'s [f64]) -> PatchCells<'s> {
        PatchCells {
            i0: belt.i0,
            i1: belt.i1,
            ny: belt.grid.ny,
            nq: belt.nq,
            margin: belt.margin,
            kc_var: &self.kc_var,
            kc_fixed: belt.kc_fixed.as_deref(),
            kd_x,
            moving: belt.moving(),
        }
    }
}

/// The solver that runs for `requested`: the modal path needs K_d(x) the same on every cell
/// across (the linear variant with no free margin strips), and `Auto` takes it there;
/// elsewhere `Auto` is left for [`start_solver`], which takes the split belt where its patch
/// iteration contracts fast enough and the block factor otherwise.
fn choose_solver(
    requested: BeltSolver,
    variant: DynamicsVariant,
    margin: usize,
) -> Result<BeltSolver, FdError> {
    let separable = variant == DynamicsVariant::Linear && margin == 0;
    match requested {
        BeltSolver::Auto if separable => Ok(BeltSolver::Modal),
        BeltSolver::Modal if !separable => Err(FdError::SolverNotApplicable {
            solver: "modal",
            reason: format!(
                "it needs the linear variant with no margin strips (here: {variant:?}, {margin} margin strips); use auto, split, block or sparse"
            ),
        }),
        chosen => Ok(chosen),
    }
}

/// d(force)/d(approach) of the static belt under the first instant's contacts: the load
/// grows by E*/D on every node in contact, less what the belt's yield gives back.
fn approach_slope(
    belt: &BeltSetup,
    loads: &LoadField<'_>,
    kc_total0: &[f64],
) -> Result<f64, FdError> {
    let n = belt.grid.len();
    let mut dload = vec![0.0; n];
    for i in belt.i0..belt.i1 {
        for q in 0..belt.nq {
            let node = belt.node(i, q);
            // load = (E*/D) w_r - p_s: in contact where it exceeds -p_s
            if loads.load[node] + loads.ps_patch[i - belt.i0] > 0.0 {
                dload[node] = belt.kd_e;
            }
        }
    }
    let du = belt::static_displacement(&belt.grid, &belt.phys, kc_total0, &dload)?;
    Ok((0..n).map(|k| dload[k] - kc_total0[k] * du[k]).sum::<f64>() * belt.grid.cell_area())
}

/// The solver `requested` (after [`choose_solver`]) set at rest at the displacement `u0`
/// under the loads at t = 0, and the solver that runs (`Auto` resolved).
fn start_solver(
    belt: &BeltSetup,
    loads: &LoadField<'_>,
    requested: BeltSolver,
    u0: &[f64],
    kd_x: &[f64],
) -> Result<(Box<dyn StepSolver>, BeltSolver), FdError> {
    let zero = vec![0.0; belt.grid.len()];
    let kc_fixed = belt.kc_fixed.as_deref();
    let kc_var = belt.moving().then_some(loads.kc_var.as_slice());
    if matches!(requested, BeltSolver::Auto | BeltSolver::Split) {
        let fixed = kc_fixed.map_or_else(|| zero.clone(), <[f64]>::to_vec);
        let mut b = SplitBelt::new(belt.grid, &belt.phys, belt.dt, &fixed, (belt.i0, belt.i1))?;
        if requested == BeltSolver::Split || b.contraction() <= split::AUTO_MAX_CONTRACTION {
            let ny = belt.grid.ny;
            let patch = belt.i0 * ny..belt.i1 * ny;
            b.set_state(u0, &zero, &loads.load, kc_var.map(|k| &k[patch]))?;
            return Ok((Box::new(b), BeltSolver::Split));
        }
    }
    Ok(match requested {
        BeltSolver::Modal => {
            let mut b = ModalBelt::new(belt.grid, &belt.phys, belt.dt, kd_x)?;
            b.set_state(u0, &zero, &loads.load)?;
            (Box::new(b), BeltSolver::Modal)
        }
        BeltSolver::Sparse => {
            let mut b = Belt::new(belt.grid, belt.phys.clone(), belt.dt, kc_fixed)?;
            b.set_state(u0, &zero, &loads.load, kc_var)?;
            (Box::new(b), BeltSolver::Sparse)
        }
        _ => {
            let mut b = Belt::new_block(belt.grid, belt.phys.clone(), belt.dt, kc_fixed)?;
            b.set_state(u0, &zero, &loads.load, kc_var)?;
            (Box::new(b), BeltSolver::Block)
        }
    })
}

/// What the time loop records.
struct Series {
    force: Vec<f64>,
    /// Belt x nodes of the probes.
    probe_nodes: Vec<usize>,
    probes: Vec<Vec<f64>>,
    snapshots: Vec<Snapshot>,
    steps: usize,
    completed: bool,
}

/// Steps the belt `n_steps` times under the moving loads, recording the contact force, the
/// probes and the snapshots; stops early when `cancel` is set.
fn time_loop(
    belt: &BeltSetup,
    loads: &mut LoadField<'_>,
    solver: &mut dyn StepSolver,
    kd_x: &[f64],
    input: &DynamicsInput<'_>,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Series, FdError> {
    let (nx, dx, dt, n_steps) = (belt.grid.nx, belt.grid.dx, belt.dt, belt.n_steps);
    let probe_nodes: Vec<usize> = input
        .probes
        .iter()
        .map(|&p| {
            let i = (p / dx + (nx / 2) as f64).round();
            i.clamp(0.0, (nx - 1) as f64) as usize
        })
        .collect();
    let mut force = Vec::with_capacity(n_steps);
    let mut probes: Vec<Vec<f64>> = vec![Vec::with_capacity(n_steps); probe_nodes.len()];
    let mut snap_times: Vec<f64> = input.snapshots.clone();
    snap_times.sort_by(f64::total_cmp);
    let mut snap_next = 0;
    let mut snapshots = Vec::new();
    let area = belt.grid.cell_area();
    let mut steps = 0;
    let mut completed = true;
    for step in 1..=n_steps {
        if cancel.load(Ordering::Relaxed) {
            completed = false;
            break;
        }
        loads.fill(belt, step);
        let cells = loads.cells(belt, kd_x);
        solver.step(&loads.load, &cells)?;
        force.push(solver.contact_force(&loads.load, &cells) * area + loads.static_force);
        for (p, &i) in probe_nodes.iter().enumerate() {
            probes[p].push(solver.probe(i, &cells));
        }
        let t = step as f64 * dt;
        while snap_next < snap_times.len() && snap_times[snap_next] <= t + 0.5 * dt {
            snapshots.push(Snapshot {
                time: t,
                w: solver.full(),
            });
            snap_next += 1;
        }
        steps = step;
        if step % 64 == 0 {
            progress(step, n_steps);
        }
    }
    progress(steps, n_steps);
    Ok(Series {
        force,
        probe_nodes,
        probes,
        snapshots,
        steps,
        completed,
    })
}
