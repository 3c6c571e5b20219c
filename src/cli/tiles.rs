//! `--tile I/N` and `--crop x0 x1 y0 y1`: which window of the frame `streak render`
//! renders.
//!
//! N tiles make a grid of C columns and R rows: C is the smallest divisor of N whose
//! square is at least N, and R is N / C (1 → 1×1, 2 → 2×1, 4 → 2×2, 6 → 3×2, 8 → 4×2,
//! 12 → 4×3, 16 → 4×4, a prime N → N×1), or the grid is given as `I/CxR`. Tiles are
//! numbered from 0, row by row from the top left: tile I is column I mod C, row I div C.
//! Its window is the crop window `c/C (c+1)/C r/R (r+1)/R` in NDC. Neighbours compute
//! their shared edge from the same two integers, so they round it to the same pixel and
//! the tiles cover the frame once.

/// The columns and rows of a tile grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Grid {
    pub cols: u32,
    pub rows: u32,
}

/// The most tiles a grid may have: far more than any frame has pixels to share out.
const MAX_TILES: u64 = 1 << 24;

impl Grid {
    /// The grid for `n` tiles (n ≥ 1): as near square as n's divisors allow, with at
    /// least as many columns as rows.
    pub fn for_count(n: u32) -> Grid {
        let cols = (1..=n)
            .find(|&d| n.is_multiple_of(d) && u64::from(d) * u64::from(d) >= u64::from(n))
            .unwrap_or(n);
        Grid {
            cols,
            rows: n / cols,
        }
    }
}

/// One tile of a grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub index: u32,
    pub grid: Grid,
}

impl Tile {
    /// Parses `I/N` or `I/CxR`.
    pub fn parse(s: &str) -> Result<Tile, String> {
        let syntax = || {
            format!(
                "--tile `{s}`: expected I/N (tile I of N, numbered from 0) or I/CxR (a grid of \
                 C columns and R rows), as in --tile 0/4 or --tile 5/4x2"
            )
        };
        let (i, n) = s.split_once('/').ok_or_else(syntax)?;
        let number = |t: &str| {
            if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
                return Err(syntax());
            }
            t.parse::<u64>().map_err(|_| syntax())
        };
        let index = number(i)?;
        let (cols, rows) = match n.split_once(['x', 'X']) {
            Some((c, r)) => (number(c)?, number(r)?),
            None => {
                let n = number(n)?;
                if n == 0 {
                    return Err(format!("--tile `{s}`: there must be at least one tile"));
                }
                if n > MAX_TILES {
                    return Err(format!("--tile `{s}`: more than {MAX_TILES} tiles"));
                }
                let g = Grid::for_count(n as u32);
                (u64::from(g.cols), u64::from(g.rows))
            }
        };
        if cols == 0 || rows == 0 {
            return Err(format!(
                "--tile `{s}`: a grid needs at least one column and one row"
            ));
        }
        if cols * rows > MAX_TILES {
            return Err(format!("--tile `{s}`: more than {MAX_TILES} tiles"));
        }
        let count = cols * rows;
        if index >= count {
            return Err(format!(
                "--tile `{s}`: tile {index} does not exist; the {cols}x{rows} grid's {count} \
                 tiles are numbered 0 to {}",
                count - 1
            ));
        }
        Ok(Tile {
            index: index as u32,
            grid: Grid {
                cols: cols as u32,
                rows: rows as u32,
            },
        })
    }

    /// Column and row, from the top left.
    pub fn place(self) -> (u32, u32) {
        (self.index % self.grid.cols, self.index / self.grid.cols)
    }

    /// The tile's crop window in NDC: `[x0, x1, y0, y1]`.
    pub fn ndc(self) -> [f64; 4] {
        let (c, r) = self.place();
        let (nc, nr) = (f64::from(self.grid.cols), f64::from(self.grid.rows));
        [
            f64::from(c) / nc,
            f64::from(c + 1) / nc,
            f64::from(r) / nr,
            f64::from(r + 1) / nr,
        ]
    }
}

/// Parses `--crop`'s four values: NDC, each in [0, 1], x0 < x1 and y0 < y1.
pub fn parse_crop(v: &[String]) -> Result<[f64; 4], String> {
    let all = v.join(" ");
    let mut w = [0.0; 4];
    for (slot, text) in w.iter_mut().zip(v) {
        *slot = text
            .parse::<f64>()
            .ok()
            .filter(|f| f.is_finite())
            .ok_or_else(|| format!("--crop `{all}`: `{text}` is not a number"))?;
    }
    if w.iter().any(|f| !(0.0..=1.0).contains(f)) {
        return Err(format!(
            "--crop `{all}`: the window is in NDC, so each value lies from 0 to 1"
        ));
    }
    if w[0] >= w[1] || w[2] >= w[3] {
        return Err(format!(
            "--crop `{all}`: the window is empty (give x0 x1 y0 y1, with x0 < x1 and y0 < y1)"
        ));
    }
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_are_as_documented() {
        let g = |n| {
            let g = Grid::for_count(n);
            (g.cols, g.rows)
        };
        assert_eq!(g(1), (1, 1));
        assert_eq!(g(2), (2, 1));
        assert_eq!(g(3), (3, 1));
        assert_eq!(g(4), (2, 2));
        assert_eq!(g(6), (3, 2));
        assert_eq!(g(8), (4, 2));
        assert_eq!(g(9), (3, 3));
        assert_eq!(g(12), (4, 3));
        assert_eq!(g(16), (4, 4));
        assert_eq!(g(7), (7, 1));
        for n in 1..200 {
            let grid = Grid::for_count(n);
            assert_eq!(grid.cols * grid.rows, n);
            assert!(grid.cols >= grid.rows);
        }
    }

    #[test]
    fn tiles_number_row_by_row_and_tile_the_unit_square() {
        for spec in ["4", "6", "3x5", "7"] {
            let first = Tile::parse(&format!("0/{spec}")).unwrap();
            let n = first.grid.cols * first.grid.rows;
            let mut area = 0.0;
            for i in 0..n {
                let t = Tile::parse(&format!("{i}/{spec}")).unwrap();
                assert_eq!(t.place(), (i % t.grid.cols, i / t.grid.cols));
                let w = t.ndc();
                area += (w[1] - w[0]) * (w[3] - w[2]);
                // The right and lower neighbours start exactly where this tile ends.
                let (c, r) = t.place();
                if c + 1 < t.grid.cols {
                    assert_eq!(
                        Tile::parse(&format!("{}/{spec}", i + 1)).unwrap().ndc()[0],
                        w[1]
                    );
                }
                if r + 1 < t.grid.rows {
                    let below = i + t.grid.cols;
                    assert_eq!(
                        Tile::parse(&format!("{below}/{spec}")).unwrap().ndc()[2],
                        w[3]
                    );
                }
            }
            assert!((area - 1.0).abs() < 1e-12, "{spec}: {area}");
        }
        let last = Tile::parse("5/3x2").unwrap();
        assert_eq!(last.place(), (2, 1));
        assert_eq!(last.ndc(), [2.0 / 3.0, 1.0, 0.5, 1.0]);
    }

    #[test]
    fn bad_tiles_say_what_is_wrong() {
        for (arg, says) in [
            ("3", "expected I/N"),
            ("a/4", "expected I/N"),
            ("-1/4", "expected I/N"),
            ("1/", "expected I/N"),
            ("1/4/2", "expected I/N"),
            ("1/2x", "expected I/N"),
            ("0/0", "at least one tile"),
            ("0/0x3", "at least one column"),
            (
                "4/4",
                "tile 4 does not exist; the 2x2 grid's 4 tiles are numbered 0 to 3",
            ),
            ("8/4x2", "numbered 0 to 7"),
            ("0/99999999999", "more than"),
            ("0/99999x99999", "more than"),
        ] {
            let e = Tile::parse(arg).unwrap_err();
            assert!(e.contains(says), "{arg}: {e}");
            assert!(e.starts_with(&format!("--tile `{arg}`")), "{e}");
        }
    }

    #[test]
    fn crops_are_checked() {
        let v = |s: &str| s.split(' ').map(String::from).collect::<Vec<_>>();
        assert_eq!(
            parse_crop(&v("0 0.5 0.25 1")).unwrap(),
            [0.0, 0.5, 0.25, 1.0]
        );
        for (arg, says) in [
            ("0 x 0 1", "`x` is not a number"),
            ("0 1 0 nan", "`nan` is not a number"),
            ("0 1.5 0 1", "from 0 to 1"),
            ("-0.1 1 0 1", "from 0 to 1"),
            ("0.5 0.5 0 1", "empty"),
            ("0 1 0.7 0.2", "empty"),
        ] {
            let e = parse_crop(&v(arg)).unwrap_err();
            assert!(e.contains(says), "{arg}: {e}");
        }
    }
}
