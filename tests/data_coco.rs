//! COCO RLE against pycocotools' own encodings (golden file made by
//! tools/coco_rle_golden.py).

use pileseg::data::coco::{mask_bbox, rle_counts, rle_from_string, rle_to_string};
use pileseg::Raster;

#[test]
fn rle_matches_pycocotools() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/coco_rle.json")).unwrap();
    let cases: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    assert_eq!(cases.len(), 6);
    for case in cases {
        let (h, w) = (case["height"].as_u64().unwrap() as usize, case["width"].as_u64().unwrap() as usize);
        let data =
            case["mask_row_major"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u8).collect();
        let mask = Raster::from_vec(w, h, data).unwrap();
        let counts = rle_counts(&mask);
        assert_eq!(counts.iter().map(|&c| c as usize).sum::<usize>(), w * h);
        let expected = case["counts"].as_str().unwrap();
        assert_eq!(rle_to_string(&counts), expected, "{w}x{h}");
        assert_eq!(rle_from_string(expected).unwrap(), counts);
        let area: u32 = counts.iter().skip(1).step_by(2).sum();
        assert_eq!(u64::from(area), case["area"].as_u64().unwrap());
        let bbox: Vec<f64> = case["bbox"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(mask_bbox(&mask).to_vec(), bbox);
    }
    assert_eq!(rle_from_string("0h"), None);
}
