//! SVG to PNG in pure Rust: `resvg` renders the plots' SVG, text set in Noto Sans (bundled with
//! the binary by the `notosans` crate, SIL Open Font License), so a PNG needs no system fonts
//! or libraries and looks the same on every machine. Also where a plot file is written, as SVG or
//! PNG by its extension.

use std::path::Path;
use std::sync::Arc;

use anyhow::{Context as _, anyhow};
use resvg::{tiny_skia, usvg};

/// Pixels per SVG user unit: the plots are laid out at 720 units wide, drawn at 1440 px so that
/// text stays sharp on high-density screens and in slides.
pub const PIXELS_PER_UNIT: f32 = 2.0;

/// The family name of the bundled font, given to SVG's generic `sans-serif`.
const FONT_FAMILY: &str = "Noto Sans";

/// Options with a font database holding only the bundled font.
fn options() -> usvg::Options<'static> {
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_font_data(notosans::REGULAR_TTF.to_vec());
    // Every generic family is the bundled font: usvg falls back to `serif` when a named family
    // is missing, so text in any family is drawn rather than dropped.
    fonts.set_sans_serif_family(FONT_FAMILY);
    fonts.set_serif_family(FONT_FAMILY);
    fonts.set_monospace_family(FONT_FAMILY);
    fonts.set_cursive_family(FONT_FAMILY);
    fonts.set_fantasy_family(FONT_FAMILY);
    usvg::Options {
        font_family: FONT_FAMILY.to_owned(),
        fontdb: Arc::new(fonts),
        ..usvg::Options::default()
    }
}

/// Renders an SVG document to PNG bytes at [`PIXELS_PER_UNIT`] pixels per unit on its own
/// background (the plots paint a white one).
pub fn png(svg: &str) -> anyhow::Result<Vec<u8>> {
    let tree = usvg::Tree::from_str(svg, &options()).context("parsing the plot's SVG")?;
    let size = tree
        .size()
        .to_int_size()
        .scale_by(PIXELS_PER_UNIT)
        .ok_or_else(|| anyhow!("the plot has no area"))?;
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| {
        anyhow!(
            "the plot is too large to draw ({}×{} px)",
            size.width(),
            size.height()
        )
    })?;
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(PIXELS_PER_UNIT, PIXELS_PER_UNIT),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().context("encoding the PNG")
}

/// The file format of a plot, from its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotFormat {
    Svg,
    Png,
}

impl PlotFormat {
    /// `.svg` or `.png` (any case); `None` for anything else.
    pub fn from_path(path: &Path) -> Option<PlotFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "svg" => Some(PlotFormat::Svg),
            "png" => Some(PlotFormat::Png),
            _ => None,
        }
    }
}

/// Writes a plot's SVG document to `path` as SVG or PNG.
pub fn write_plot(path: &Path, format: PlotFormat, svg: &str) -> anyhow::Result<()> {
    let bytes = match format {
        PlotFormat::Svg => svg.as_bytes().to_vec(),
        PlotFormat::Png => png(svg)?,
    };
    std::fs::write(path, bytes).with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dark pixels (every channel below 128) of a PNG, decoded by tiny-skia.
    fn dark_pixels(png_bytes: &[u8]) -> (u32, u32, usize) {
        let pixmap = tiny_skia::Pixmap::decode_png(png_bytes).unwrap();
        let dark = pixmap
            .pixels()
            .iter()
            .filter(|p| p.red() < 128 && p.green() < 128 && p.blue() < 128 && p.alpha() > 128)
            .count();
        (pixmap.width(), pixmap.height(), dark)
    }

    fn page(body: &str) -> String {
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="50" font-family="sans-serif" font-size="20"><rect width="100%" height="100%" fill="white"/>{body}</svg>"#
        )
    }

    #[test]
    fn text_is_drawn_with_the_bundled_font() {
        let (w, h, none) = dark_pixels(&png(&page("")).unwrap());
        assert_eq!((w, h, none), (400, 100, 0));
        // Without a font, usvg drops text silently: dark pixels prove the glyphs were drawn.
        // "Kick 0.80" at 20 units is ≈ 90 × 15 units of glyph box, a few hundred pixels of ink
        // at 2 px per unit; the bound is far below that and far above anti-aliasing noise.
        let (_, _, ink) =
            dark_pixels(&png(&page(r#"<text x="10" y="30">Kick 0.80</text>"#)).unwrap());
        assert!(ink > 300, "{ink} dark pixels");
        // A family we do not bundle falls back to the bundled font instead of vanishing.
        let (_, _, other) = dark_pixels(
            &png(&page(
                r#"<text x="10" y="30" font-family="Helvetica">Kick 0.80</text>"#,
            ))
            .unwrap(),
        );
        assert!(other > 300, "{other} dark pixels");
    }

    #[test]
    fn plot_formats_come_from_the_extension() {
        assert_eq!(
            PlotFormat::from_path(Path::new("a/b.SVG")),
            Some(PlotFormat::Svg)
        );
        assert_eq!(
            PlotFormat::from_path(Path::new("b.png")),
            Some(PlotFormat::Png)
        );
        assert_eq!(PlotFormat::from_path(Path::new("b.pdf")), None);
        assert_eq!(PlotFormat::from_path(Path::new("png")), None);
    }

    #[test]
    fn bad_svg_is_an_error() {
        assert!(png("<svg").is_err());
    }
}
