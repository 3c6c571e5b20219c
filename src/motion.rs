//! `Motion<T>`: a value with explicit key times. A single key is the fast path, so a static
//! scene pays nothing for the motion machinery.

use smallvec::SmallVec;

/// Values that can be blended between motion keys.
pub trait Lerp: Clone {
    fn lerp(&self, other: &Self, t: f64) -> Self;
}

impl Lerp for f64 {
    fn lerp(&self, other: &Self, t: f64) -> Self {
        self + (other - self) * t
    }
}

impl Lerp for glam::DVec3 {
    fn lerp(&self, other: &Self, t: f64) -> Self {
        *self + (*other - *self) * t
    }
}

impl Lerp for glam::Vec3 {
    fn lerp(&self, other: &Self, t: f64) -> Self {
        *self + (*other - *self) * t as f32
    }
}

/// A value at one or more increasing times.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion<T> {
    Static(T),
    Keyed {
        times: SmallVec<[f64; 4]>,
        values: SmallVec<[T; 2]>,
    },
}

impl<T: Clone> Motion<T> {
    /// Keys from parallel lists. One key, or keys that are all the same time, collapse to
    /// the static form. Callers check that the lengths agree and the times increase.
    pub fn from_keys(times: &[f64], values: Vec<T>) -> Self
    where
        T: PartialEq,
    {
        debug_assert_eq!(times.len(), values.len());
        if values.len() == 1 || values.windows(2).all(|w| w[0] == w[1]) {
            return Motion::Static(values.into_iter().next().expect("at least one key"));
        }
        Motion::Keyed {
            times: times.iter().copied().collect(),
            // Collected, not converted: a Vec's spare capacity would keep two keys on the
            // heap (SmallVec::from(Vec) reuses the allocation) instead of inline.
            values: values.into_iter().collect(),
        }
    }

    pub fn is_static(&self) -> bool {
        matches!(self, Motion::Static(_))
    }

    pub fn first(&self) -> &T {
        match self {
            Motion::Static(v) => v,
            Motion::Keyed { values, .. } => &values[0],
        }
    }

    pub fn len(&self) -> usize {
        match self {
            Motion::Static(_) => 1,
            Motion::Keyed { values, .. } => values.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        false
    }

    pub fn times(&self) -> &[f64] {
        match self {
            Motion::Static(_) => &[],
            Motion::Keyed { times, .. } => times,
        }
    }

    pub fn values(&self) -> &[T] {
        match self {
            Motion::Static(v) => std::slice::from_ref(v),
            Motion::Keyed { values, .. } => values,
        }
    }

    /// Applies `f` to every key, keeping the times.
    pub fn map<U: Clone>(&self, mut f: impl FnMut(&T) -> U) -> Motion<U> {
        match self {
            Motion::Static(v) => Motion::Static(f(v)),
            Motion::Keyed { times, values } => Motion::Keyed {
                times: times.clone(),
                values: values.iter().map(f).collect(),
            },
        }
    }
}

/// Where time `t` falls among `times`: the segment index and the blend within it.
/// Times before the first key hold the first key; after the last, the last.
pub fn segment(times: &[f64], t: f64) -> (usize, f64) {
    let n = times.len();
    if n < 2 || t <= times[0] {
        return (0, 0.0);
    }
    if t >= times[n - 1] {
        return (n - 2, 1.0);
    }
    let i = times
        .partition_point(|&k| k <= t)
        .saturating_sub(1)
        .min(n - 2);
    let span = times[i + 1] - times[i];
    let u = if span > 0.0 {
        (t - times[i]) / span
    } else {
        0.0
    };
    (i, u.clamp(0.0, 1.0))
}

impl<T: Lerp> Motion<T> {
    /// The value at time `t`, interpolated linearly between keys.
    pub fn at(&self, t: f64) -> T {
        match self {
            Motion::Static(v) => v.clone(),
            Motion::Keyed { times, values } => {
                let (i, u) = segment(times, t);
                values[i].lerp(&values[i + 1], u)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_fast_path_and_collapse() {
        let m = Motion::from_keys(&[0.0, 1.0], vec![2.0, 2.0]);
        assert!(m.is_static());
        assert_eq!(m.at(0.3), 2.0);
    }

    #[test]
    fn interpolates_uneven_keys_and_holds_ends() {
        let m = Motion::from_keys(&[0.0, 0.25, 1.0], vec![0.0, 1.0, 4.0]);
        assert_eq!(m.at(0.125), 0.5);
        assert_eq!(m.at(0.625), 2.5);
        assert_eq!(m.at(-1.0), 0.0);
        assert_eq!(m.at(2.0), 4.0);
    }
}
