//! Small SVG plots (line and polar), written by hand: viewable in any browser and embeddable in
//! the Markdown report, with no font or image library to install.

use std::fmt::Write;

const COLOURS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#17becf",
];

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn nice_range(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// A ring step of 1, 2, 2.5 or 5 × 10^k such that at most four rings cover `max`.
fn nice_step(max: f64) -> f64 {
    let raw = (max / 4.0).max(1e-12);
    let decade = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .find(|step| *step >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0 * decade)
}

/// `v` with as many decimals as `step` needs (0.5 → "0.5", 2.5 → "2.5", 20 → "20").
fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-(step.log10().floor())).max(0.0) as usize
        + usize::from((step / 10f64.powf(step.log10().floor()) - 2.5).abs() < 1e-9);
    format!("{v:.decimals$}")
}

/// Time series: `series` are (label, points (x, y)).
pub fn line_plot(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> String {
    let (w, h, l, r, t, b) = (800.0, 360.0, 70.0, 20.0, 30.0, 45.0);
    let pts = series.iter().flat_map(|(_, p)| p.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in pts {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    let (y0, y1) = nice_range(y0, y1);
    let (x0, x1) = if x1 > x0 { (x0, x1) } else { (0.0, 1.0) };
    let sx = |x: f64| l + (x - x0) / (x1 - x0) * (w - l - r);
    let sy = |y: f64| h - b - (y - y0) / (y1 - y0) * (h - t - b);
    let mut s = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n");
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/><text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">{}</text>", w / 2.0, esc(title));
    let _ = writeln!(
        s,
        "<rect x=\"{l}\" y=\"{t}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#888\"/>",
        w - l - r,
        h - t - b
    );
    for k in 0..=4 {
        let yv = y0 + (y1 - y0) * k as f64 / 4.0;
        let xv = x0 + (x1 - x0) * k as f64 / 4.0;
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.3}</text>",
            l - 5.0,
            sy(yv) + 4.0,
            yv
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{:.0}</text>",
            sx(xv),
            h - b + 16.0,
            xv
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
        w / 2.0,
        h - 8.0,
        esc(x_label)
    );
    let _ = writeln!(
        s,
        "<text x=\"14\" y=\"{}\" transform=\"rotate(-90 14 {})\" text-anchor=\"middle\">{}</text>",
        h / 2.0,
        h / 2.0,
        esc(y_label)
    );
    for (i, (label, p)) in series.iter().enumerate() {
        let c = COLOURS[i % COLOURS.len()];
        let mut d = String::new();
        for (k, (x, y)) in p.iter().enumerate() {
            let _ = write!(
                d,
                "{}{:.1},{:.1}",
                if k == 0 { "M" } else { " L" },
                sx(*x),
                sy(*y)
            );
        }
        let _ = writeln!(
            s,
            "<path d=\"{d}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"1.2\"/>"
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" fill=\"{c}\">{}</text>",
            l + 10.0 + 130.0 * i as f64,
            t + 14.0,
            esc(label)
        );
    }
    s + "</svg>\n"
}

/// Polar plot of `values` against directions (deg, towards, clockwise from north at the top).
pub fn polar_plot(title: &str, unit: &str, directions_deg: &[f64], values: &[f64]) -> String {
    polar_series(
        title,
        unit,
        directions_deg,
        &[(String::new(), values.to_vec())],
    )
}

/// Polar plot of several closed curves over the same directions (deg, clockwise from the top),
/// radius |value|, with a legend below the plot (off the data) when there is more than one.
pub fn polar_series(
    title: &str,
    unit: &str,
    directions_deg: &[f64],
    series: &[(String, Vec<f64>)],
) -> String {
    let (w, cx, cy, rad) = (420.0, 210.0, 225.0, 160.0);
    let legend_rows = if series.len() > 1 {
        series.len().div_ceil(2)
    } else {
        0
    };
    let height = 440.0 + 18.0 * legend_rows as f64;
    let largest = series
        .iter()
        .flat_map(|(_, v)| v.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-9);
    // Rings at round values; the outer ring is the first that holds the largest value.
    let step = nice_step(largest);
    let rings = ((largest / step) - 1e-9).ceil().clamp(1.0, 4.0) as usize;
    let vmax = step * rings as f64;
    let mut s = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{height}\" font-family=\"sans-serif\" font-size=\"12\">\n");
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/><text x=\"{}\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">{}</text>", w / 2.0, esc(title));
    for k in 1..=rings {
        let r = rad * k as f64 / rings as f64;
        let _ = writeln!(s, "<circle cx=\"{cx}\" cy=\"{cy}\" r=\"{r:.1}\" fill=\"none\" stroke=\"#ccc\"/><text x=\"{:.1}\" y=\"{:.1}\" fill=\"#888\">{} {}</text>", cx + 3.0, cy - r - 2.0, tick_label(step * k as f64, step), esc(unit));
    }
    for deg in (0..360).step_by(45) {
        let a = (deg as f64).to_radians();
        let _ = writeln!(s, "<line x1=\"{cx}\" y1=\"{cy}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#ddd\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{deg}°</text>",
            cx + rad * a.sin(), cy - rad * a.cos(), cx + (rad + 14.0) * a.sin(), cy - (rad + 14.0) * a.cos() + 4.0);
    }
    for (i, (label, values)) in series.iter().enumerate() {
        let c = COLOURS[i % COLOURS.len()];
        let mut d = String::new();
        for (k, (deg, v)) in directions_deg.iter().zip(values).enumerate() {
            let a = deg.to_radians();
            let r = rad * v.abs() / vmax;
            let _ = write!(
                d,
                "{}{:.1},{:.1}",
                if k == 0 { "M" } else { " L" },
                cx + r * a.sin(),
                cy - r * a.cos()
            );
        }
        let fill = if i == 0 {
            "rgba(31,119,180,0.15)"
        } else {
            "none"
        };
        let dash = if i > 0 && series.len() > 2 && i + 1 < series.len() {
            " stroke-dasharray=\"4 3\""
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "<path d=\"{d} Z\" fill=\"{fill}\" stroke=\"{c}\" stroke-width=\"1.5\"{dash}/>"
        );
        if legend_rows > 0 {
            let (col, row) = (i % 2, i / 2);
            let (x, y) = (20.0 + 200.0 * col as f64, 440.0 + 18.0 * row as f64);
            let _ = writeln!(s, "<line x1=\"{x}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{c}\" stroke-width=\"2\"{dash}/><text x=\"{:.1}\" y=\"{y:.1}\">{}</text>", y - 4.0, x + 18.0, y - 4.0, x + 24.0, esc(label));
        }
    }
    s + "</svg>\n"
}

#[cfg(test)]
mod tick_tests {
    use super::*;

    #[test]
    fn polar_rings_are_round_values_covering_the_largest() {
        assert_eq!(nice_step(2.58), 1.0);
        assert_eq!(nice_step(4.0), 1.0);
        assert_eq!(nice_step(4.1), 2.0);
        assert_eq!(nice_step(9.0), 2.5);
        assert_eq!(nice_step(12.86), 5.0);
        assert_eq!(nice_step(0.3), 0.1);
        assert_eq!(tick_label(0.5, 0.5), "0.5");
        assert_eq!(tick_label(7.5, 2.5), "7.5");
        assert_eq!(tick_label(20.0, 5.0), "20");
        assert_eq!(tick_label(0.75, 0.25), "0.75");
        let svg = polar_plot("t", "m", &[0.0, 90.0, 180.0], &[1.0, 2.58, 0.5]);
        for ring in ["1 m<", "2 m<", "3 m<"] {
            assert!(svg.contains(ring), "{ring}: {svg}");
        }
        assert!(!svg.contains("4 m<") && !svg.contains("0.645"), "{svg}");
    }
}
