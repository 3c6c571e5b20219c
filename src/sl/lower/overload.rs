//! Choosing among a library function's signatures for the arguments given: argument
//! letters, arity and the return type a signature gives.

use super::*;

/// The letter of argument `k` in a signature, with `?` skipped and `*` repeating.
pub(super) fn arg_letter(args: &str, k: usize) -> Option<char> {
    let letters: Vec<char> = args.chars().filter(|&c| c != '?').collect();
    // A letter followed by `*` repeats for every later argument.
    match letters.iter().position(|&c| c == '*') {
        Some(star) if k + 1 >= star => star.checked_sub(1).map(|p| letters[p]),
        _ => letters.get(k).copied(),
    }
}

/// Arity bounds of a signature: (least, most; None for any).
pub(super) fn arity(args: &str) -> (usize, Option<usize>) {
    let mut min = 0;
    let mut max = 0;
    let mut optional = false;
    let mut star = false;
    for c in args.chars() {
        match c {
            '?' => optional = true,
            '*' => {
                star = true;
                // The starred letter itself was counted as required: it may be absent.
                if !optional {
                    min -= 1;
                }
                max -= 1;
            }
            _ => {
                if !optional {
                    min += 1;
                }
                max += 1;
            }
        }
    }
    (min, if star { None } else { Some(max) })
}

/// How well a value fits a signature letter: 3 exactly, 2 within a family (point,
/// vector, normal), 1 by spreading a float; None not at all.
pub(super) fn fit(letter: char, b: Base) -> Option<u32> {
    match letter.to_ascii_lowercase() {
        'f' => (b == Base::Float).then_some(3),
        'c' => match b {
            Base::Color => Some(3),
            Base::Float => Some(1),
            _ => None,
        },
        'p' => match b {
            Base::Point | Base::Vector | Base::Normal => Some(3),
            Base::Float => Some(1),
            _ => None,
        },
        't' => match b {
            b if b.is_triple() => Some(2),
            Base::Float => Some(1),
            _ => None,
        },
        'm' => match b {
            Base::Matrix => Some(3),
            _ => None,
        },
        's' => (b == Base::String).then_some(3),
        'a' => (b != Base::Void).then_some(1),
        _ => None,
    }
}

pub(super) fn ret_base(sig: &Sig, vals: &[Val], want: Option<Base>) -> Base {
    match sig.ret {
        'f' => Base::Float,
        'c' => Base::Color,
        'p' => Base::Point,
        'v' => Base::Vector,
        'n' => Base::Normal,
        'm' => Base::Matrix,
        's' => Base::String,
        'x' => Base::Void,
        '0' => vals.first().map_or(Base::Float, |v| v.ty.base),
        '1' => vals.get(1).map_or(Base::Float, |v| v.ty.base),
        'M' => {
            let a = vals.first().map_or(Base::Float, |v| v.ty.base);
            let b = vals.get(1).map_or(Base::Float, |v| v.ty.base);
            if a == Base::Float { b } else { a }
        }
        'w' => match want {
            Some(Base::Color) => Base::Color,
            Some(Base::Point) => Base::Point,
            Some(Base::Vector) | Some(Base::Normal) => Base::Vector,
            _ => Base::Float,
        },
        _ => Base::Float,
    }
}

pub(super) fn resolve(
    name: &str,
    vals: &[Val],
    want: Option<Base>,
) -> Option<(&'static Sig, Base)> {
    let mut best: Option<(u32, &'static Sig)> = None;
    for s in builtins::named(name) {
        let (lo, hi) = arity(s.args);
        if vals.len() < lo || hi.is_some_and(|h| vals.len() > h) {
            continue;
        }
        let mut score = 0;
        let mut ok = true;
        let mut family: Option<bool> = None;
        for (k, v) in vals.iter().enumerate() {
            let Some(letter) = arg_letter(s.args, k) else {
                ok = false;
                break;
            };
            match fit(letter, v.ty.base) {
                Some(f) => score += f,
                None => {
                    ok = false;
                    break;
                }
            }
            // 't' arguments of one call are all colours or all spatial.
            if letter == 't' && v.ty.base.is_triple() {
                let is_color = v.ty.base == Base::Color;
                if family.is_some_and(|f| f != is_color) {
                    ok = false;
                    break;
                }
                family = Some(is_color);
            }
        }
        if !ok {
            continue;
        }
        let rb = ret_base(s, vals, want);
        if want == Some(rb) {
            score += 1;
        }
        if best.is_none_or(|(b, _)| score > b) {
            best = Some((score, s));
        }
    }
    best.map(|(_, s)| (s, ret_base(s, vals, want)))
}
