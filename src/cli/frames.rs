//! `--frames A-B[,C…]`: which frames of a stream `streak render` renders, by frame number
//! (FrameBegin's, or a world's place in the stream when it has no frame block).

/// A set of frame numbers as inclusive ranges, in the order given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frames {
    ranges: Vec<(i32, i32)>,
    text: String,
}

impl Frames {
    pub fn parse(s: &str) -> Result<Frames, String> {
        let syntax = |item: &str| {
            format!(
                "--frames `{s}`: `{item}` is not a frame number or a range A-B (frames are \
                 numbers from 0, as in --frames 1-10,12,20-24)"
            )
        };
        let number = |t: &str, item: &str| {
            if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
                return Err(syntax(item));
            }
            t.parse::<i32>()
                .map_err(|_| format!("--frames `{s}`: `{t}` is too large a frame number"))
        };
        let mut ranges = Vec::new();
        for item in s.split(',') {
            let item = item.trim();
            let (a, b) = match item.split_once('-') {
                Some((a, b)) => (number(a, item)?, number(b, item)?),
                None => {
                    let n = number(item, item)?;
                    (n, n)
                }
            };
            if a > b {
                return Err(format!(
                    "--frames `{s}`: the range `{item}` runs backwards; write {b}-{a}"
                ));
            }
            ranges.push((a, b));
        }
        Ok(Frames {
            ranges,
            text: s.to_string(),
        })
    }

    pub fn contains(&self, frame: i32) -> bool {
        self.ranges.iter().any(|&(a, b)| (a..=b).contains(&frame))
    }

    /// The selected frames not in `present`, as ranges, lowest first.
    pub fn missing(&self, present: &[i32]) -> Vec<(i32, i32)> {
        let mut present = present.to_vec();
        present.sort_unstable();
        let mut ranges = self.ranges.clone();
        ranges.sort_unstable();
        let mut out: Vec<(i32, i32)> = Vec::new();
        let mut push = |a: i32, b: i32| match out.last_mut() {
            Some(last) if a <= last.1.saturating_add(1) => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        };
        // In i64, so that the frame after i32::MAX exists.
        for (a, b) in ranges {
            let mut next = i64::from(a);
            for &p in present.iter().filter(|&&p| (a..=b).contains(&p)) {
                if i64::from(p) > next {
                    push(next as i32, p - 1);
                }
                next = next.max(i64::from(p) + 1);
            }
            if next <= i64::from(b) {
                push(next as i32, b);
            }
        }
        out
    }

    /// How the user wrote it.
    pub fn text(&self) -> &str {
        &self.text
    }
}

/// Ranges as `1-3, 7`.
pub fn describe(ranges: &[(i32, i32)]) -> String {
    let parts: Vec<String> = ranges
        .iter()
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}-{b}")
            }
        })
        .collect();
    parts.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_single_frames() {
        let f = Frames::parse("1-3,7, 10-10").unwrap();
        let chosen: Vec<i32> = (0..12).filter(|&n| f.contains(n)).collect();
        assert_eq!(chosen, [1, 2, 3, 7, 10]);
        assert_eq!(f.text(), "1-3,7, 10-10");
    }

    #[test]
    fn missing_frames_are_the_selected_ones_not_present() {
        let f = Frames::parse("1-5,9,20-21").unwrap();
        assert_eq!(f.missing(&[1, 2, 3, 4, 5, 9, 20, 21]), []);
        assert_eq!(f.missing(&[2, 4, 9]), [(1, 1), (3, 3), (5, 5), (20, 21)]);
        assert_eq!(f.missing(&[]), [(1, 5), (9, 9), (20, 21)]);
        assert_eq!(describe(&f.missing(&[1, 2, 3])), "4-5, 9, 20-21");
        // Frames outside the selection do not count, and overlapping ranges merge.
        let g = Frames::parse("3-6,5-8").unwrap();
        assert_eq!(g.missing(&[1, 6, 100]), [(3, 5), (7, 8)]);
        let top = Frames::parse(&format!("{}", i32::MAX)).unwrap();
        assert_eq!(top.missing(&[i32::MAX]), []);
        assert_eq!(top.missing(&[]), [(i32::MAX, i32::MAX)]);
    }

    #[test]
    fn bad_selections_say_what_is_wrong() {
        for (arg, says) in [
            ("", "`` is not a frame number"),
            ("1,,2", "`` is not a frame number"),
            ("a-3", "`a-3` is not a frame number"),
            ("1-", "`1-` is not"),
            ("-3", "`-3` is not"),
            ("1-2-3", "`1-2-3` is not"),
            ("5-2", "the range `5-2` runs backwards; write 2-5"),
            ("99999999999", "too large"),
        ] {
            let e = Frames::parse(arg).unwrap_err();
            assert!(e.contains(says), "{arg}: {e}");
            assert!(e.starts_with(&format!("--frames `{arg}`")), "{e}");
        }
    }
}
