//! Transforms under motion: a chain of factors, each one request with its own keys.
//! Rotate keeps angles, Translate vectors, ConcatTransform matrices, so the chain can be
//! evaluated exactly at any time: a moving Rotate under a moving Translate sweeps an arc,
//! and a Rotate of several turns turns several times. Static neighbours are multiplied
//! together, so a static chain is a single matrix.

use glam::{DMat3, DMat4, DQuat, DVec3, DVec4};
use smallvec::{SmallVec, smallvec};

use std::sync::Arc;

use crate::motion::{Lerp, Motion};
use crate::rib::{Diagnostics, Kind, Request, Typed};

/// One transform request's value at one key.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    Translate(DVec3),
    /// Angle in degrees, about an axis.
    Rotate(f64, DVec3),
    Scale(DVec3),
    /// Angle in degrees, then the two direction vectors.
    /// Boxed for the same reason as Matrix: 56 bytes against Rotate's 32.
    Skew(Box<(f64, DVec3, DVec3)>),
    /// Boxed: a matrix is 128 bytes, four times any other op, and every factor of every
    /// chain would otherwise be that large.
    Matrix(Box<DMat4>),
    Perspective(f64),
}

/// The most a Rotate may turn between two of its motion keys, in degrees: 21⅓ turns, what
/// the renderer's sub-keys can follow (256 a segment, 30° each; `reyes::grid`). A larger
/// turn is rendered as the one with the same fraction of a turn and as many whole turns as
/// fit (`cap_key_turns`): past a few turns the blur is a ring whatever their number, while
/// sub-keys too far apart would draw chords across it.
pub const MAX_KEY_TURN_DEG: f64 = 7680.0;

/// Caps the turn between neighbouring Rotate keys at MAX_KEY_TURN_DEG, keeping each turn's
/// direction and its fraction of a turn; returns the index of the first key whose turn to
/// it was capped, and that turn.
pub fn cap_key_turns(ops: &mut [Op]) -> Option<(usize, f64)> {
    let mut first = None;
    // The previous key's angle as given and as capped.
    let mut prev = None;
    for (k, op) in ops.iter_mut().enumerate() {
        let Op::Rotate(angle, _) = op else {
            return first;
        };
        let given = *angle;
        if let Some((given_prev, capped_prev)) = prev {
            let turn: f64 = given - given_prev;
            if turn.abs() > MAX_KEY_TURN_DEG {
                let part = turn.abs().rem_euclid(360.0);
                let whole = ((MAX_KEY_TURN_DEG - part) / 360.0).floor() * 360.0;
                *angle = capped_prev + turn.signum() * (whole + part);
                first.get_or_insert((k, turn));
            } else {
                *angle = capped_prev + turn;
            }
        }
        prev = Some((given, *angle));
    }
    first
}

/// RIB matrices are row-major for row vectors, which is glam's column-major layout.
pub fn rib_matrix(m: &[f64]) -> DMat4 {
    let mut a = [0.0; 16];
    a.copy_from_slice(&m[..16]);
    DMat4::from_cols_array(&a)
}

/// The shear that rotates `d1` by `angle` towards `d2` (RISpec Skew), or None when the
/// angle reaches or passes `d2` (an infinite shear).
pub fn skew_matrix(angle: f64, d1: DVec3, d2: DVec3) -> Option<DMat4> {
    let a = d2.try_normalize()?;
    let d1 = d1.try_normalize()?;
    let along = d1.dot(a);
    let perp = d1 - a * along;
    let q = perp.length();
    if q < 1e-12 {
        return None;
    }
    let n = perp / q;
    let alpha = along.atan2(q);
    let target = alpha + angle.to_radians();
    if target.abs() >= std::f64::consts::FRAC_PI_2 - 1e-9 {
        return None;
    }
    let s = target.tan() - alpha.tan();
    // x' = x + s (x . n) a
    let m3 = DMat3::IDENTITY + DMat3::from_cols(a * n.x * s, a * n.y * s, a * n.z * s);
    Some(DMat4::from_mat3(m3))
}

impl Op {
    pub fn matrix(&self) -> DMat4 {
        match self {
            Op::Translate(v) => DMat4::from_translation(*v),
            Op::Rotate(deg, axis) => match axis.try_normalize() {
                Some(a) => DMat4::from_axis_angle(a, deg.to_radians()),
                None => DMat4::IDENTITY,
            },
            Op::Scale(s) => DMat4::from_scale(*s),
            Op::Skew(s) => skew_matrix(s.0, s.1, s.2).unwrap_or(DMat4::IDENTITY),
            Op::Matrix(m) => **m,
            Op::Perspective(fov) => {
                let t = (fov.to_radians() * 0.5).tan();
                // x/(z t), y/(z t), with z kept for depth ordering (RISpec Perspective).
                DMat4::from_cols(
                    DVec4::new(1.0 / t, 0.0, 0.0, 0.0),
                    DVec4::new(0.0, 1.0 / t, 0.0, 0.0),
                    DVec4::new(0.0, 0.0, 1.0, 1.0),
                    DVec4::new(0.0, 0.0, -1.0, 0.0),
                )
            }
        }
    }

    pub fn same_kind(&self, o: &Op) -> bool {
        std::mem::discriminant(self) == std::mem::discriminant(o)
    }
}

/// A matrix split into translation, rotation and scale/shear, for interpolating raw matrix
/// keys. The rotation is blended along the shorter arc, so two raw-matrix keys can express
/// at most half a turn between them.
#[derive(Clone, Copy, Debug)]
struct Decomposed {
    t: DVec3,
    r: DQuat,
    /// Upper-triangular scale and shear (columns).
    s: DMat3,
    /// The projective row, blended linearly.
    w: DVec4,
}

fn decompose(m: &DMat4) -> Decomposed {
    let m3 = DMat3::from_mat4(*m);
    // Gram-Schmidt QR: m3 = Q R with Q a rotation and R upper triangular.
    let (c0, c1, c2) = (m3.x_axis, m3.y_axis, m3.z_axis);
    let q0 = c0.try_normalize().unwrap_or(DVec3::X);
    let c1o = c1 - q0 * q0.dot(c1);
    let q1 = c1o
        .try_normalize()
        .unwrap_or_else(|| q0.any_orthonormal_vector());
    let c2o = c2 - q0 * q0.dot(c2) - q1 * q1.dot(c2);
    let mut q2 = c2o.try_normalize().unwrap_or_else(|| q0.cross(q1));
    let mut r = DMat3::from_cols(
        DVec3::new(q0.dot(c0), 0.0, 0.0),
        DVec3::new(q0.dot(c1), q1.dot(c1), 0.0),
        DVec3::new(q0.dot(c2), q1.dot(c2), q2.dot(c2)),
    );
    if DMat3::from_cols(q0, q1, q2).determinant() < 0.0 {
        // Keep Q a proper rotation; the mirror moves into R's last row.
        q2 = -q2;
        r.x_axis.z = -r.x_axis.z;
        r.y_axis.z = -r.y_axis.z;
        r.z_axis.z = -r.z_axis.z;
    }
    let rot = DQuat::from_mat3(&DMat3::from_cols(q0, q1, q2)).normalize();
    Decomposed {
        t: m.w_axis.truncate(),
        r: rot,
        s: r,
        w: m.row(3),
    }
}

fn recompose(d: &Decomposed) -> DMat4 {
    let m3 = DMat3::from_quat(d.r) * d.s;
    let mut m = DMat4::from_mat3(m3);
    m.w_axis = d.t.extend(1.0);
    let row = d.w;
    // Put back the projective row (normally 0 0 0 1).
    m.x_axis.w = row.x;
    m.y_axis.w = row.y;
    m.z_axis.w = row.z;
    m.w_axis.w = row.w;
    m
}

impl Lerp for Op {
    fn lerp(&self, o: &Self, t: f64) -> Self {
        let m = |a: f64, b: f64| a + (b - a) * t;
        match (self, o) {
            (Op::Translate(a), Op::Translate(b)) => Op::Translate(DVec3::lerp(*a, *b, t)),
            (Op::Rotate(a, x), Op::Rotate(b, y)) => {
                // Angles blend as numbers (several turns stay several turns); axes blend
                // directionally.
                let axis = if x == y {
                    *x
                } else {
                    x.normalize_or_zero().lerp(y.normalize_or_zero(), t)
                };
                Op::Rotate(m(*a, *b), axis)
            }
            (Op::Scale(a), Op::Scale(b)) => Op::Scale(DVec3::lerp(*a, *b, t)),
            (Op::Skew(x), Op::Skew(y)) => Op::Skew(Box::new((
                m(x.0, y.0),
                DVec3::lerp(x.1, y.1, t),
                DVec3::lerp(x.2, y.2, t),
            ))),
            (Op::Perspective(a), Op::Perspective(b)) => Op::Perspective(m(*a, *b)),
            (Op::Matrix(a), Op::Matrix(b)) => {
                let (da, db) = (decompose(a), decompose(b));
                let mut rb = db.r;
                if da.r.dot(rb) < 0.0 {
                    rb = -rb;
                }
                let s = DMat3::from_cols(
                    da.s.x_axis.lerp(db.s.x_axis, t),
                    da.s.y_axis.lerp(db.s.y_axis, t),
                    da.s.z_axis.lerp(db.s.z_axis, t),
                );
                Op::Matrix(Box::new(recompose(&Decomposed {
                    t: da.t.lerp(db.t, t),
                    r: da.r.slerp(rb, t),
                    s,
                    w: da.w.lerp(db.w, t),
                })))
            }
            _ => self.clone(),
        }
    }
}

/// One factor of a chain: a static one inline, a moving one shared. A chain is copied
/// whenever a transform request follows a primitive or a procedural that holds it (copy on
/// write), and a walking character's forearm sits under five five-key Rotates and a
/// five-key Translate: shared, the copy is a pointer per moving factor rather than some
/// 400 bytes of keys each.
#[derive(Clone, Debug, PartialEq)]
enum Factor {
    Static(Op),
    Moving(std::sync::Arc<Motion<Op>>),
}

impl Factor {
    fn of(f: Motion<Op>) -> Factor {
        match f {
            Motion::Static(op) => Factor::Static(op),
            keyed => Factor::Moving(std::sync::Arc::new(keyed)),
        }
    }

    fn is_static(&self) -> bool {
        matches!(self, Factor::Static(_))
    }

    fn matrix_at(&self, t: f64) -> DMat4 {
        match self {
            Factor::Static(op) => op.matrix(),
            Factor::Moving(m) => m.at(t).matrix(),
        }
    }
}

/// Whether two transform values are the same bit for bit (so evaluate identically).
fn same_op(a: &Op, b: &Op) -> bool {
    let v = |a: &DVec3, b: &DVec3| a.to_array().map(f64::to_bits) == b.to_array().map(f64::to_bits);
    let f = |a: f64, b: f64| a.to_bits() == b.to_bits();
    match (a, b) {
        (Op::Translate(a), Op::Translate(b)) | (Op::Scale(a), Op::Scale(b)) => v(a, b),
        (Op::Rotate(a, u), Op::Rotate(b, w)) => f(*a, *b) && v(u, w),
        (Op::Skew(a), Op::Skew(b)) => f(a.0, b.0) && v(&a.1, &b.1) && v(&a.2, &b.2),
        (Op::Matrix(a), Op::Matrix(b)) => {
            a.to_cols_array().map(f64::to_bits) == b.to_cols_array().map(f64::to_bits)
        }
        (Op::Perspective(a), Op::Perspective(b)) => f(*a, *b),
        _ => false,
    }
}

fn same_motion(a: &Motion<Op>, b: &Motion<Op>) -> bool {
    match (a, b) {
        (
            Motion::Keyed {
                times: ta,
                values: va,
            },
            Motion::Keyed {
                times: tb,
                values: vb,
            },
        ) => {
            ta.len() == tb.len()
                && va.len() == vb.len()
                && ta.iter().zip(tb).all(|(a, b)| a.to_bits() == b.to_bits())
                && va.iter().zip(vb).all(|(a, b)| same_op(a, b))
        }
        (Motion::Static(a), Motion::Static(b)) => same_op(a, b),
        _ => false,
    }
}

/// FNV-1a over 64-bit words: a motion's fingerprint (`fingerprint`).
struct Fnv(u64);

impl Fnv {
    fn mix(&mut self, x: f64) {
        self.0 = (self.0 ^ x.to_bits()).wrapping_mul(0x0100_0000_01b3);
    }

    fn mix3(&mut self, v: &DVec3) {
        self.mix(v.x);
        self.mix(v.y);
        self.mix(v.z);
    }

    fn op(&mut self, o: &Op) {
        match o {
            Op::Translate(v) | Op::Scale(v) => self.mix3(v),
            Op::Rotate(a, v) => {
                self.mix(*a);
                self.mix3(v);
            }
            Op::Skew(s) => {
                self.mix(s.0);
                self.mix3(&s.1);
                self.mix3(&s.2);
            }
            Op::Matrix(m) => m.to_cols_array().iter().for_each(|&x| self.mix(x)),
            Op::Perspective(f) => self.mix(*f),
        }
    }
}

/// A hash of a motion's bits: equal for motions `same_motion` finds the same, so that a
/// factor need be compared in full only with those whose fingerprint it shares. (Ops of
/// different kinds may collide; the full comparison tells them apart.)
fn fingerprint(m: &Motion<Op>) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    match m {
        Motion::Keyed { times, values } => {
            times.iter().for_each(|&t| h.mix(t));
            values.iter().for_each(|v| h.op(v));
        }
        Motion::Static(o) => h.op(o),
    }
    h.0
}

/// The last few moving factors a scene builder made, so that one given again, bit for bit,
/// is held once: a walking crowd's characters of one walk phase travel by the same keys
/// (in their own frames), and each would otherwise hold its own 400 bytes of them. Each is
/// kept with its fingerprint, which a miss compares instead of the keys.
#[derive(Clone, Debug, Default)]
pub struct RecentFactors(std::collections::VecDeque<(u64, std::sync::Arc<Motion<Op>>)>);

impl RecentFactors {
    /// Enough for the phases of a crowd.
    const KEPT: usize = 16;

    fn share(&mut self, f: Motion<Op>) -> std::sync::Arc<Motion<Op>> {
        let print = fingerprint(&f);
        if let Some((_, old)) = self
            .0
            .iter()
            .find(|(p, old)| *p == print && same_motion(old, &f))
        {
            return old.clone();
        }
        let new = std::sync::Arc::new(f);
        if self.0.len() == Self::KEPT {
            self.0.pop_back();
        }
        self.0.push_front((print, new.clone()));
        new
    }
}

/// The current transform: `factors[0] * factors[1] * ...`, mapping the current space to
/// its parent space.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    factors: SmallVec<[Factor; 2]>,
}

impl Default for Chain {
    fn default() -> Self {
        Chain::identity()
    }
}

impl Chain {
    pub fn identity() -> Self {
        Chain {
            factors: smallvec![Factor::Static(Op::Matrix(Box::new(DMat4::IDENTITY)))],
        }
    }

    pub fn from_matrix(m: DMat4) -> Self {
        Chain {
            factors: smallvec![Factor::Static(Op::Matrix(Box::new(m)))],
        }
    }

    pub fn is_static(&self) -> bool {
        self.factors.iter().all(Factor::is_static)
    }

    /// Whether the chain is the identity as `identity` makes it: the one factor `push`
    /// replaces by the first static op pushed.
    fn is_identity(&self) -> bool {
        matches!(&self.factors[..], [Factor::Static(Op::Matrix(m))] if **m == DMat4::IDENTITY)
    }

    /// An upper bound, in degrees, on how far the chain turns anything between `t0` and
    /// `t1`, when no key of it lies strictly between them: Rotate factors count their angle
    /// change (several turns stay several turns), raw matrix keys the angle between their
    /// rotations.
    pub fn turn_between(&self, t0: f64, t1: f64) -> f64 {
        self.factors
            .iter()
            .map(|f| match f {
                Factor::Static(_) => 0.0,
                Factor::Moving(keyed) => match (keyed.at(t0), keyed.at(t1)) {
                    (Op::Rotate(a, _), Op::Rotate(b, _)) => (b - a).abs(),
                    (Op::Matrix(a), Op::Matrix(b)) => {
                        let (qa, qb) = (decompose(&a).r, decompose(&b).r);
                        2.0 * qa.dot(qb).abs().min(1.0).acos().to_degrees()
                    }
                    (Op::Skew(a), Op::Skew(b)) => (b.0 - a.0).abs(),
                    _ => 0.0,
                },
            })
            .sum()
    }

    /// Whether only translations move, around affine static factors: then every point's
    /// path is straight between the chain's key times (the static linear parts carry the
    /// lerped offsets linearly), so boxes at those times bound it exactly.
    pub fn moves_only_by_translation(&self) -> bool {
        self.factors.iter().all(|f| match f {
            Factor::Static(op) => match op {
                Op::Perspective(_) => false,
                Op::Matrix(m) => m.row(3) == glam::DVec4::W,
                _ => true,
            },
            Factor::Moving(m) => matches!(&**m, Motion::Keyed { values, .. }
                if values.iter().all(|v| matches!(v, Op::Translate(_)))),
        })
    }

    /// Every key time of every moving factor, sorted and deduplicated.
    pub fn key_times(&self) -> SmallVec<[f64; 4]> {
        let mut t: SmallVec<[f64; 4]> = self
            .factors
            .iter()
            .flat_map(|f| match f {
                Factor::Static(_) => &[][..],
                Factor::Moving(m) => m.times(),
            })
            .copied()
            .collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }

    /// Appends a factor on the object side (RenderMan's concatenation order).
    pub fn push(&mut self, f: Motion<Op>) {
        let only = self.factors.len() == 1;
        match (f, self.factors.last_mut()) {
            // A first op on the identity is the op itself, kept as it is: a Translate
            // needs no boxed matrix (every figure of a stand-in crowd is one).
            (Motion::Static(op), Some(Factor::Static(Op::Matrix(m))))
                if only && **m == DMat4::IDENTITY =>
            {
                self.factors[0] = Factor::Static(op);
            }
            (Motion::Static(op), Some(Factor::Static(Op::Matrix(m)))) => **m *= op.matrix(),
            (Motion::Static(op), Some(Factor::Static(last))) => {
                *last = Op::Matrix(Box::new(last.matrix() * op.matrix()));
            }
            (f, _) => self.factors.push(Factor::of(f)),
        }
    }

    /// `push`, holding a moving factor once when it is the same as one of `recent`.
    pub fn push_shared(&mut self, f: Motion<Op>, recent: &mut RecentFactors) {
        if f.is_static() {
            self.push(f);
        } else {
            self.factors.push(Factor::Moving(recent.share(f)));
        }
    }

    /// Composes `self * other`.
    pub fn then(&self, other: &Chain) -> Chain {
        let mut c = self.clone();
        for f in &other.factors {
            match (f, c.factors.last_mut()) {
                (Factor::Static(op), Some(Factor::Static(last))) => {
                    *last = Op::Matrix(Box::new(last.matrix() * op.matrix()));
                }
                _ => c.factors.push(f.clone()),
            }
        }
        c
    }

    /// The matrix at time `t`.
    pub fn at(&self, t: f64) -> DMat4 {
        let mut m = DMat4::IDENTITY;
        let mut first = true;
        for f in &self.factors {
            let fm = f.matrix_at(t);
            m = if first { fm } else { m * fm };
            first = false;
        }
        m
    }

    /// The matrix when the chain is static.
    pub fn static_matrix(&self) -> Option<DMat4> {
        self.is_static().then(|| self.at(0.0))
    }

    /// How many factors the chain has (static neighbours count as one).
    pub fn factor_count(&self) -> usize {
        self.factors.len()
    }
}

/// Whether `kind` is a request [`apply`] carries out: one that changes the current
/// transform by a factor, or Identity.
pub fn applies_to(kind: Kind) -> bool {
    matches!(
        kind,
        Kind::Identity
            | Kind::Transform
            | Kind::ConcatTransform
            | Kind::Translate
            | Kind::Rotate
            | Kind::Scale
            | Kind::Skew
            | Kind::Perspective
    )
}

/// The factor a transform request adds: None for any other request (Identity included),
/// an error for a skew that cannot be made.
pub fn op_of(req: &Request) -> Result<Option<Op>, String> {
    let v3 = |v: &[f64]| DVec3::new(v[0], v[1], v[2]);
    Ok(Some(match req.typed() {
        Typed::Translate { xyz } => Op::Translate(v3(xyz)),
        Typed::Rotate { angle_axis } => Op::Rotate(angle_axis[0], v3(&angle_axis[1..])),
        Typed::Scale { xyz } => Op::Scale(v3(xyz)),
        Typed::Skew { angle_axes: a } => {
            let (angle, d1, d2) = (a[0], v3(&a[1..4]), v3(&a[4..7]));
            if skew_matrix(angle, d1, d2).is_none() {
                return Err("the skew angle reaches the second vector, or a vector is zero".into());
            }
            Op::Skew(Box::new((angle, d1, d2)))
        }
        Typed::ConcatTransform { matrix } | Typed::Transform { matrix } => {
            Op::Matrix(Box::new(rib_matrix(matrix)))
        }
        Typed::Perspective { fov } => Op::Perspective(fov),
        _ => return Ok(None),
    }))
}

/// Warns of a singular matrix request (the first key's, in a motion block).
fn warn_singular(req: &Request, op: &Op, diags: &mut Diagnostics) {
    if let Op::Matrix(m) = op
        && (m.determinant().abs() < 1e-300 || !m.is_finite())
    {
        diags.warning(
            &req.loc,
            format!("{}: the matrix is singular", req.kind.name()),
        );
    }
}

/// Carries out transform requests on the current transform `chain`: one request, or a
/// motion block's keys (`reqs`, all of one kind, at `times`). Moving factors go through
/// `recent`, so that one repeated bit for bit is held once.
pub fn apply(
    chain: &mut Arc<Chain>,
    recent: &mut RecentFactors,
    reqs: &[Request],
    times: &[f64],
    diags: &mut Diagnostics,
) {
    // One request outside a motion block, most of a scene's, needs no list of keys.
    let [req] = reqs else {
        return apply_keys(chain, recent, reqs, times, diags);
    };
    if req.kind == Kind::Identity {
        *chain = Arc::new(Chain::identity());
        return;
    }
    let op = match op_of(req) {
        Ok(Some(op)) => op,
        // Only transform requests come here.
        Ok(None) => return,
        Err(e) => {
            diags.error(&req.loc, format!("{}: {e}", req.kind.name()));
            return;
        }
    };
    warn_singular(req, &op, diags);
    if req.kind == Kind::Transform {
        *chain = Arc::new(Chain::identity());
    }
    push_onto(chain, Motion::Static(op), recent);
}

/// `Arc::make_mut(chain).push_shared(f, recent)`, with a shortcut for the first transform
/// of an attribute block at world level: there the chain is the identity, shared with the
/// saved state, and a static op on it leaves a chain of that op alone (`Chain::push`).
/// Made so directly, the identity's boxed matrix is not first cloned, compared and freed:
/// one allocation and a 128-byte copy fewer for every figure of a crowd.
fn push_onto(chain: &mut Arc<Chain>, f: Motion<Op>, recent: &mut RecentFactors) {
    let shared_identity = Arc::strong_count(chain) > 1 && chain.is_identity();
    match f {
        Motion::Static(op) if shared_identity => {
            *chain = Arc::new(Chain {
                factors: smallvec![Factor::Static(op)],
            })
        }
        f => Arc::make_mut(chain).push_shared(f, recent),
    }
}

/// `apply` for a motion block's keys.
fn apply_keys(
    chain: &mut Arc<Chain>,
    recent: &mut RecentFactors,
    reqs: &[Request],
    times: &[f64],
    diags: &mut Diagnostics,
) {
    // Inline for the two keys most blocks have: a crowd has one block a figure.
    let ops: Result<SmallVec<[Op; 2]>, String> = reqs
        .iter()
        .map(|r| op_of(r).map(|o| o.expect("transform kind")))
        .collect();
    let mut ops = match ops {
        Ok(o) => o,
        Err(e) => {
            diags.error(&reqs[0].loc, format!("{}: {e}", reqs[0].kind.name()));
            return;
        }
    };
    warn_singular(&reqs[0], &ops[0], diags);
    if let Some((k, turn)) = cap_key_turns(&mut ops)
        && let (Op::Rotate(a, _), Op::Rotate(b, _)) = (&ops[k - 1], &ops[k])
    {
        diags.warning(
            &reqs[k].loc,
            format!(
                "Rotate: {turn:.6e} degrees from the previous key is more than the \
                 {MAX_KEY_TURN_DEG} that motion blur follows; rendered as {:.1}, the same \
                 fraction of a turn",
                b - a
            ),
        );
    }
    // What `Motion::from_keys` makes (one key, or keys all the same, are static), from
    // keys already in the motion's own small vector.
    let f = if ops.len() == 1 || ops.windows(2).all(|w| w[0] == w[1]) {
        Motion::Static(ops.swap_remove(0))
    } else {
        Motion::Keyed {
            times: times.iter().copied().collect(),
            values: ops,
        }
    };
    if reqs[0].kind == Kind::Transform {
        // Transform replaces the current transform (object to world inside the world).
        *chain = Arc::new(Chain::identity());
    }
    push_onto(chain, f, recent);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DMat4, b: DMat4) -> bool {
        a.abs_diff_eq(b, 1e-9)
    }

    /// The shortcut for a static op on a shared identity chain gives the chain `push` gives,
    /// and leaves the chain it was shared with the identity.
    #[test]
    fn a_shared_identity_takes_an_op_as_push_does() {
        let mut recent = RecentFactors::default();
        for op in [
            Op::Translate(DVec3::new(-60.155, 0.0, -0.0)),
            Op::Rotate(30.0, DVec3::Y),
            Op::Matrix(Box::new(DMat4::from_cols_array(&[
                2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 2.0, 3.0, 1.0,
            ]))),
        ] {
            let mut expected = Chain::identity();
            expected.push(Motion::Static(op.clone()));
            let mut chain = Arc::new(Chain::identity());
            let saved = chain.clone();
            push_onto(&mut chain, Motion::Static(op.clone()), &mut recent);
            assert_eq!(*chain, expected, "{op:?}");
            assert!(saved.is_identity());
            // Not shared: the chain itself is pushed onto, to the same result.
            let mut alone = Arc::new(Chain::identity());
            push_onto(&mut alone, Motion::Static(op), &mut recent);
            assert_eq!(*alone, expected);
        }
        // A chain that is not the identity is not replaced.
        let mut chain = Arc::new(Chain::from_matrix(DMat4::from_scale(DVec3::splat(2.0))));
        let _saved = chain.clone();
        push_onto(
            &mut chain,
            Motion::Static(Op::Translate(DVec3::X)),
            &mut recent,
        );
        assert!(close(
            chain.at(0.0),
            DMat4::from_scale(DVec3::splat(2.0)) * DMat4::from_translation(DVec3::X)
        ));
    }

    /// Every waiting procedural holds a chain: two-key factors must stay inline and small
    /// (a boxed matrix, keys in the motion's own small vectors).
    #[test]
    fn moving_factors_are_compact() {
        assert!(
            std::mem::size_of::<Op>() <= 40,
            "{}",
            std::mem::size_of::<Op>()
        );
        let keys = vec![Op::Translate(DVec3::ZERO), Op::Translate(DVec3::X)];
        let m = Motion::from_keys(&[0.0, 1.0], keys);
        let Motion::Keyed { values, times } = &m else {
            panic!("two different keys are keyed")
        };
        assert!(!values.spilled() && !times.spilled());
        // Moving factors are shared, so a chain of two holds two pointers' worth.
        assert!(
            std::mem::size_of::<Chain>() <= 96,
            "{}",
            std::mem::size_of::<Chain>()
        );
    }

    /// A moving factor given again bit for bit is held once; one that differs in any bit
    /// (here only the sign of a zero) is not, since it could evaluate differently.
    #[test]
    fn repeated_moving_factors_are_held_once() {
        let walk = |z: f64| {
            Motion::from_keys(
                &[0.0, 0.5, 1.0],
                vec![
                    Op::Translate(DVec3::new(0.0, 0.0, z)),
                    Op::Translate(DVec3::new(0.0, 0.1, 0.2)),
                    Op::Translate(DVec3::new(0.0, 0.0, 0.4)),
                ],
            )
        };
        let mut recent = RecentFactors::default();
        let (mut a, mut b, mut c) = (Chain::identity(), Chain::identity(), Chain::identity());
        a.push_shared(walk(0.0), &mut recent);
        b.push_shared(walk(0.0), &mut recent);
        c.push_shared(walk(-0.0), &mut recent);
        let moving = |c: &Chain| match &c.factors[1] {
            Factor::Moving(m) => m.clone(),
            Factor::Static(_) => panic!("the walk moves"),
        };
        assert!(std::sync::Arc::ptr_eq(&moving(&a), &moving(&b)));
        assert!(!std::sync::Arc::ptr_eq(&moving(&a), &moving(&c)));
        assert_eq!(a.at(0.25), b.at(0.25));
    }

    #[test]
    fn static_factors_collapse() {
        let mut c = Chain::identity();
        c.push(Motion::Static(Op::Translate(DVec3::new(1.0, 2.0, 3.0))));
        c.push(Motion::Static(Op::Scale(DVec3::splat(2.0))));
        assert_eq!(c.factor_count(), 1);
        let p = c.at(0.0).transform_point3(DVec3::ONE);
        assert!((p - DVec3::new(3.0, 4.0, 5.0)).length() < 1e-12);
    }

    #[test]
    fn moving_rotate_under_moving_translate_sweeps_an_arc() {
        let mut c = Chain::identity();
        c.push(Motion::from_keys(
            &[0.0, 1.0],
            vec![
                Op::Translate(DVec3::ZERO),
                Op::Translate(DVec3::new(0.0, 0.0, 10.0)),
            ],
        ));
        c.push(Motion::from_keys(
            &[0.0, 1.0],
            vec![Op::Rotate(0.0, DVec3::Z), Op::Rotate(180.0, DVec3::Z)],
        ));
        let p = c.at(0.5).transform_point3(DVec3::X);
        // Half way: rotated 90 degrees, translated 5: on the arc, not the chord.
        assert!((p - DVec3::new(0.0, 1.0, 5.0)).length() < 1e-12, "{p}");
    }

    #[test]
    fn several_turns_stay_several_turns() {
        let mut c = Chain::identity();
        c.push(Motion::from_keys(
            &[0.0, 1.0],
            vec![Op::Rotate(0.0, DVec3::Z), Op::Rotate(1080.0, DVec3::Z)],
        ));
        for i in 0..=12 {
            let t = i as f64 / 12.0;
            let a = (1080.0 * t).to_radians();
            let p = c.at(t).transform_point3(DVec3::X);
            assert!((p - DVec3::new(a.cos(), a.sin(), 0.0)).length() < 1e-9);
        }
    }

    #[test]
    fn rotate_keys_beyond_what_sub_keys_follow_keep_their_fraction_of_a_turn() {
        let rot = |a: f64| Op::Rotate(a, DVec3::Z);
        let angles = |ops: &[Op]| {
            ops.iter()
                .map(|o| match o {
                    Op::Rotate(a, _) => *a,
                    _ => f64::NAN,
                })
                .collect::<Vec<_>>()
        };
        // 1e6 = 2777 turns and 280 degrees: 20 turns and 280 fit. The next key keeps its
        // own turn of 10, and a backward turn keeps its direction.
        let mut ops = vec![
            rot(5.0),
            rot(5.0 + 1e6),
            rot(15.0 + 1e6),
            rot(15.0 + 1e6 - 8000.0),
        ];
        assert_eq!(cap_key_turns(&mut ops), Some((1, 1e6)));
        assert_eq!(angles(&ops), [5.0, 7485.0, 7495.0, 7495.0 - 7640.0]);
        let mut ops = vec![rot(0.0), rot(7680.0), rot(0.0)];
        assert_eq!(cap_key_turns(&mut ops), None);
        assert_eq!(angles(&ops), [0.0, 7680.0, 0.0]);
    }

    #[test]
    fn matrix_keys_decompose_and_interpolate() {
        let a = DMat4::from_scale_rotation_translation(
            DVec3::new(1.0, 2.0, 3.0),
            DQuat::from_rotation_y(0.3),
            DVec3::new(1.0, 0.0, 0.0),
        );
        let b = DMat4::from_scale_rotation_translation(
            DVec3::new(2.0, 2.0, 1.0),
            DQuat::from_rotation_y(1.3),
            DVec3::new(0.0, 5.0, 0.0),
        );
        let ia = Op::Matrix(Box::new(a))
            .lerp(&Op::Matrix(Box::new(b)), 0.0)
            .matrix();
        let ib = Op::Matrix(Box::new(a))
            .lerp(&Op::Matrix(Box::new(b)), 1.0)
            .matrix();
        assert!(close(ia, a) && close(ib, b));
        let mid = Op::Matrix(Box::new(a))
            .lerp(&Op::Matrix(Box::new(b)), 0.5)
            .matrix();
        let want = DMat4::from_scale_rotation_translation(
            DVec3::new(1.5, 2.0, 2.0),
            DQuat::from_rotation_y(0.8),
            DVec3::new(0.5, 2.5, 0.0),
        );
        assert!(close(mid, want), "{mid} {want}");
        // A mirror survives the round trip.
        let m = DMat4::from_scale(DVec3::new(-1.0, 1.0, 1.0));
        assert!(close(
            Op::Matrix(Box::new(m))
                .lerp(&Op::Matrix(Box::new(m)), 0.5)
                .matrix(),
            m
        ));
    }

    #[test]
    fn skew_moves_along_second_vector() {
        let m = skew_matrix(45.0, DVec3::Y, DVec3::X).unwrap();
        let p = m.transform_point3(DVec3::Y);
        assert!((p - DVec3::new(1.0, 1.0, 0.0)).length() < 1e-12, "{p}");
        assert!(skew_matrix(90.0, DVec3::Y, DVec3::X).is_none());
    }
}
