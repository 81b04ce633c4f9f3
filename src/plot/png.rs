//! PNG rendering of the SVG pictures, isolated here because only it needs the renderer, which
//! is built with the `png` feature (on by default). Without it, rendering returns
//! [`Error::Render`] saying so.

use super::svg::Figure;
use crate::error::Error;

impl Figure {
    /// The picture rendered to PNG (text drawn with a system sans-serif font when one exists;
    /// without any font the text is left out and everything else is drawn).
    ///
    /// # Errors
    /// [`Error::Render`] if the renderer rejects the document (it never should).
    pub fn to_png(&self) -> Result<Vec<u8>, Error> {
        svg_to_png(&self.to_svg())
    }
}

/// Renders an SVG document to PNG at its own pixel size.
///
/// # Errors
/// [`Error::Render`] if the document cannot be parsed or rendered, or if this build has no
/// renderer (the `png` feature is off).
#[cfg(not(feature = "png"))]
pub fn svg_to_png(_svg: &str) -> Result<Vec<u8>, Error> {
    Err(Error::Render {
        message: "this build has no PNG renderer (build the `grasp` package with its `png` \
                  feature, which is on by default)"
            .into(),
    })
}

/// Renders an SVG document to PNG at its own pixel size.
///
/// # Errors
/// [`Error::Render`] if the document cannot be parsed or rendered.
#[cfg(feature = "png")]
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, Error> {
    use resvg::{tiny_skia, usvg};
    let mut opt = usvg::Options::default();
    {
        let db = opt.fontdb_mut();
        db.load_system_fonts();
        let preferred = [
            "DejaVu Sans",
            "Liberation Sans",
            "Noto Sans",
            "Arial",
            "Helvetica",
        ];
        let family = preferred
            .iter()
            .find(|f| {
                db.faces()
                    .any(|face| face.families.iter().any(|(n, _)| n == *f))
            })
            .map(|f| f.to_string())
            .or_else(|| {
                db.faces()
                    .next()
                    .and_then(|f| f.families.first().map(|(n, _)| n.clone()))
            });
        if let Some(family) = family {
            db.set_sans_serif_family(family.clone());
            opt.font_family = family;
        }
    }
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| Error::Render {
        message: e.to_string(),
    })?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| Error::Render {
            message: "the picture has zero size".into(),
        })?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| Error::Render {
        message: format!("cannot encode PNG: {e}"),
    })
}
