//! `adaptune identify --plot FILE.png` (issue 23 §1): the PNG is written, decodes, has the
//! documented size, shows the fit and the validation (not a blank or one-colour image),
//! says so when there is no held-out validation, and goes through the output plan: it
//! never replaces the session, the arm file or a PNG it did not write.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, s, temp_dir};

use adaptune::plot::identify_png::{HEIGHT_PX, WIDTH_PX};
use std::path::{Path, PathBuf};

/// A 20 s session of the bench preset (SR demand) on an arm that is not the nominal one
/// (masses +20%, friction, a torque scale of 0.8 on joint 2), as a CSV with its sidecar.
fn session(dir: &Path) -> PathBuf {
    let preset = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/presets/table2.toml"),
    )
    .expect("the preset");
    let scenario = preset.replace("masses_kg = [2.35, 3.0]", "masses_kg = [2.82, 3.6]")
        + "\n[arm_effects]\nviscous_nm_s_per_rad = [0.5, 0.3]\ncoulomb_nm = [0.4, 0.3]\n\
           torque_scale = [1.0, 0.8]\n";
    let file = dir.join("arm.toml");
    std::fs::write(&file, scenario).expect("scenario");
    let csv = dir.join("session.csv");
    let o = adaptune(&[
        "run",
        "--scenario",
        s(&file),
        "--csv",
        s(&csv),
        "--duration",
        "20",
    ]);
    assert!(
        o.status.success(),
        "run: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    csv
}

/// A decoded PNG: its size, RGB pixels and its iTXt `Description`.
struct Decoded {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
    description: String,
}

fn decode(path: &Path) -> Decoded {
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("the PNG"));
    let mut reader = png::Decoder::new(file).read_info().expect("a PNG header");
    let description = reader
        .info()
        .utf8_text
        .iter()
        .find(|c| c.keyword == "Description")
        .map(|c| c.get_text().expect("UTF-8 text"))
        .unwrap_or_default();
    let mut buf = vec![0; reader.output_buffer_size().expect("a size")];
    let frame = reader.next_frame(&mut buf).expect("the image decodes");
    assert_eq!(frame.color_type, png::ColorType::Rgb);
    buf.truncate(frame.buffer_size());
    Decoded {
        width: frame.width,
        height: frame.height,
        rgb: buf,
        description,
    }
}

/// How many pixels are within 40 (sum of channel differences) of `color`.
fn pixels_near(img: &Decoded, color: [u8; 3]) -> usize {
    img.rgb
        .chunks_exact(3)
        .filter(|p| (0..3).map(|i| p[i].abs_diff(color[i]) as u32).sum::<u32>() < 40)
        .count()
}

/// The variance of the pixels' brightness.
fn variance(img: &Decoded) -> f64 {
    let v: Vec<f64> = img
        .rgb
        .chunks_exact(3)
        .map(|p| p.iter().map(|&c| c as f64).sum::<f64>() / 3.0)
        .collect();
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64
}

fn identify_ok(args: &[&str]) -> String {
    let o = adaptune(args);
    assert!(
        o.status.success(),
        "identify: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn the_plot_is_a_png_of_the_documented_size_showing_the_fit_and_the_validation() {
    let dir = temp_dir("identify-plot");
    let csv = session(&dir);
    let plot = dir.join("fit.png");
    let stderr = identify_ok(&["identify", s(&csv), "--plot", s(&plot)]);
    assert!(stderr.contains("(--plot)"), "{stderr}");
    let img = decode(&plot);
    assert_eq!((img.width, img.height), (WIDTH_PX, HEIGHT_PX));
    assert!(variance(&img) > 100.0, "nearly blank: {}", variance(&img));
    // The identified model (blue) and the nominal arm (orange) are both drawn, over
    // more than a few pixels.
    let blue = pixels_near(&img, [31, 119, 180]);
    let orange = pixels_near(&img, [230, 97, 1]);
    assert!(
        blue > 5_000 && orange > 2_000,
        "blue {blue}, orange {orange}"
    );
    // The titles carry the figures.
    for needle in [
        "Joint 1: commanded torque, R² = ",
        "Joint 2: commanded torque, R² = ",
        "Joint 1: held-out q, RMS error identified ",
        "Joint 2: q predicted − recorded",
        "condition number",
    ] {
        assert!(
            img.description.contains(needle),
            "{needle:?} not in {}",
            img.description
        );
    }
    // A second run replaces its own plot.
    identify_ok(&["identify", s(&csv), "--plot", s(&plot)]);
    std::fs::remove_dir_all(&dir).expect("cleans up");
}

#[test]
fn without_a_held_out_part_the_plot_says_so_instead_of_failing() {
    let dir = temp_dir("identify-plot-novalid");
    let csv = session(&dir);
    let plot = dir.join("fit.png");
    identify_ok(&[
        "identify",
        s(&csv),
        "--validate-split",
        "1",
        "--plot",
        s(&plot),
    ]);
    let img = decode(&plot);
    assert_eq!((img.width, img.height), (WIDTH_PX, HEIGHT_PX));
    assert!(
        img.description.contains("Joint 1: no held-out validation")
            && img.description.contains("--validate-split 1"),
        "{}",
        img.description
    );
    assert!(
        !img.description.contains("held-out q"),
        "{}",
        img.description
    );
    // The torque fit is still drawn; the nominal arm (only in the validation) is not.
    assert!(pixels_near(&img, [31, 119, 180]) > 2_000);
    assert_eq!(pixels_near(&img, [230, 97, 1]), 0);
    std::fs::remove_dir_all(&dir).expect("cleans up");
}

#[test]
fn the_plot_never_replaces_the_session_the_arm_file_or_a_png_it_did_not_write() {
    let dir = temp_dir("identify-plot-plan");
    let csv = session(&dir);
    let before = std::fs::read(&csv).expect("the session");
    // The session, through a symlink with a .png name.
    let link = dir.join("link.png");
    std::os::unix::fs::symlink(&csv, &link).expect("symlink");
    assert_fails_naming(
        &adaptune(&["identify", s(&csv), "--plot", s(&link)]),
        &[
            "--plot",
            "link.png",
            "the session this identification reads",
        ],
    );
    assert_eq!(std::fs::read(&csv).expect("the session"), before);
    // The same file as --out.
    let both = dir.join("both.png");
    assert_fails_naming(
        &adaptune(&["identify", s(&csv), "--out", s(&both), "--plot", s(&both)]),
        &["--out", "--plot", "the same file"],
    );
    // A PNG from elsewhere (no adaptune Software chunk) is kept.
    let photo = dir.join("photo.png");
    image::RgbImage::from_pixel(4, 4, image::Rgb([1, 2, 3]))
        .save(&photo)
        .expect("a PNG");
    let photo_bytes = std::fs::read(&photo).expect("the photo");
    assert_fails_naming(
        &adaptune(&["identify", s(&csv), "--plot", s(&photo)]),
        &[
            "--plot",
            "photo.png",
            "is not a plot adaptune identify wrote",
        ],
    );
    assert_eq!(std::fs::read(&photo).expect("the photo"), photo_bytes);
    // Not a PNG name; a directory that does not exist.
    assert_fails_naming(
        &adaptune(&["identify", s(&csv), "--plot", s(&dir.join("fit.jpg"))]),
        &["--plot", "fit.jpg", ".png"],
    );
    let nowhere = dir.join("no-such-dir").join("fit.png");
    assert_fails_naming(
        &adaptune(&["identify", s(&csv), "--plot", s(&nowhere)]),
        &["--plot", "no-such-dir", "does not exist"],
    );
    std::fs::remove_dir_all(&dir).expect("cleans up");
}
