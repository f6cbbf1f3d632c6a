//! Dataset roots: the same seed gives the same bytes; a killed run resumes to the same
//! bytes as an uninterrupted one; shards together equal the whole; incompatible settings
//! are refused; the reader and COCO export see every scene.

mod tree_util;

use pileseg::data::coco::{write_coco, RleFormat};
use pileseg::data::{generate_dataset, Dataset, GeneratorConfig, SceneGenerator, Shard};
use std::path::{Path, PathBuf};
use tree_util::files;

const SEED: u64 = 99;
const SCENES: u64 = 3;

fn generator() -> SceneGenerator {
    let config = GeneratorConfig {
        objects: [2, 4],
        release_interval_s: 0.1,
        settle_limit_s: 1.5,
        ..GeneratorConfig::with_size(96, 72)
    };
    SceneGenerator::new(&config).unwrap()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pileseg-dataset-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run(root: &Path, g: &SceneGenerator, shard: Shard) -> pileseg::data::dataset::GenerateReport {
    generate_dataset(root, g, SEED, SCENES, shard, &|_, _| {}).unwrap()
}

#[test]
fn same_seed_same_bytes_resume_and_shards() {
    let g = generator();
    let (a, b, c) = (temp("a"), temp("b"), temp("c"));
    let first = run(&a, &g, Shard::ALL);
    assert_eq!((first.generated, first.skipped), (SCENES, 0));
    let reference = files(&a);
    assert_eq!(reference.len(), 1 + 8 * SCENES as usize, "{:?}", reference.keys().collect::<Vec<_>>());
    assert!(reference.contains_key("dataset.json") && reference.contains_key("scene_000002/scene.json"));

    // Same seed, another run: same bytes.
    run(&b, &g, Shard::ALL);
    assert!(files(&b) == reference, "two runs with one seed differ");

    // A killed run: scene 1 half written (no scene.json, a truncated file, a temp file),
    // scene 2 never started. Resuming redoes exactly those and ends identical.
    let s1 = b.join("scene_000001");
    std::fs::remove_file(s1.join("scene.json")).unwrap();
    std::fs::write(s1.join("labels.png"), b"half a png").unwrap();
    std::fs::write(s1.join(".depth.png.12345.tmp"), b"junk").unwrap();
    std::fs::remove_dir_all(b.join("scene_000002")).unwrap();
    let resumed = run(&b, &g, Shard::ALL);
    assert_eq!((resumed.generated, resumed.skipped), (2, 1));
    assert!(files(&b) == reference, "a resumed run differs from an uninterrupted one");

    // Shards 0/2 and 1/2 together make the same dataset.
    let s0 = run(&c, &g, "0/2".parse().unwrap());
    let s1 = run(&c, &g, "1/2".parse().unwrap());
    assert_eq!(s0.generated + s1.generated, SCENES);
    assert!(files(&c) == reference, "sharded generation differs");

    // Reading back, and COCO over all scenes.
    let dataset = Dataset::open(&a).unwrap();
    assert_eq!(dataset.len(), SCENES as usize);
    assert_eq!(dataset.settings.seed, SEED);
    assert_eq!(dataset.settings.version, env!("CARGO_PKG_VERSION"));
    let scene = dataset.scene(2).unwrap();
    assert_eq!(scene.meta.seed, pileseg::data::dataset::scene_seed(SEED, 2));
    let coco_path = a.join("coco.json");
    write_coco(&a, &dataset.indices, &dataset.settings.categories, RleFormat::Compressed, &coco_path)
        .unwrap();
    let coco: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&coco_path).unwrap()).unwrap();
    assert_eq!(coco["images"].as_array().unwrap().len(), SCENES as usize);
    let visible = (0..dataset.len())
        .map(|k| dataset.scene(k).unwrap().meta.objects.iter().filter(|o| o.visible_px > 0).count())
        .sum::<usize>();
    assert_eq!(coco["annotations"].as_array().unwrap().len(), visible);

    // Other settings on the same root are refused, naming dataset.json.
    let other = SceneGenerator::new(&GeneratorConfig { objects: [3, 3], ..g.config.clone() }).unwrap();
    let e = generate_dataset(&a, &other, SEED, SCENES, Shard::ALL, &|_, _| {}).unwrap_err().to_string();
    assert!(e.contains("dataset.json"), "{e}");
    for dir in [a, b, c] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn shards_split_the_index_range() {
    let parts: Vec<_> = (0..3).map(|i| Shard { index: i, count: 3 }.range(10)).collect();
    assert_eq!(parts, vec![0..3, 3..6, 6..10]);
    assert!(
        "2/2".parse::<Shard>().is_err() && "a/2".parse::<Shard>().is_err() && "1/0".parse::<Shard>().is_err()
    );
    assert_eq!("1/4".parse::<Shard>().unwrap(), Shard { index: 1, count: 4 });
}
