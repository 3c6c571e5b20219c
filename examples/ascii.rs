//! Prints a RIB file's alpha channel as ASCII art (a debugging aid).
fn main() {
    let path = std::env::args().nth(1).expect("usage: ascii FILE.rib");
    let src = std::fs::read(&path).expect("readable file");
    let (frames, d) = streak::session::render_rib(&src, &path, 2);
    for m in &d.items {
        eprintln!("{m}");
    }
    for f in frames {
        let img = &f.result.image;
        for y in 0..img.height {
            let row: String = (0..img.width)
                .map(|x| {
                    let a = img.rgba[(y * img.width + x) as usize][3];
                    if a >= 1.0 {
                        '#'
                    } else if a > 0.5 {
                        '+'
                    } else if a > 0.0 {
                        '.'
                    } else {
                        ' '
                    }
                })
                .collect();
            println!("|{row}|");
        }
    }
}
