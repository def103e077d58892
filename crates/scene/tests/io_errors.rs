//! Bad input is an error that names the file and the place, never a panic.

use glam::Vec3;
use sasra_scene::{io, Aabb, BoxFaces, Class, Mesh, SceneError};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

fn temp_dir(name: &str) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("sasra-io-err-{}-{n}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let path = temp_dir(name).join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn boxes() -> Mesh {
    let mut m = Mesh::new();
    let b = Aabb::from_corners(Vec3::ZERO, Vec3::ONE);
    m.push_box(&b, BoxFaces::ALL, Class::BED, 4, [1, 2, 3]);
    m
}

fn exported(name: &str) -> PathBuf {
    let path = temp_dir(name).join(name);
    io::export(&boxes(), &path).unwrap();
    path
}

/// The import error's message, checked to be an `Invalid` or `Syntax` error naming the file.
fn import_error(path: &Path) -> String {
    let err = io::import(path).expect_err("bad input must not import");
    assert!(
        matches!(err, SceneError::Invalid { .. } | SceneError::Syntax { .. }),
        "{err:?}"
    );
    let message = err.to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "{message}"
    );
    message
}

fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut doc: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    edit(&mut doc);
    std::fs::write(path, serde_json::to_vec(&doc).unwrap()).unwrap();
}

#[test]
fn truncated_glb() {
    let path = exported("cut.glb");
    let bytes = std::fs::read(&path).unwrap();
    for len in [0, 3, 11, 12, 19, 40, bytes.len() / 2, bytes.len() - 1] {
        std::fs::write(&path, &bytes[..len]).unwrap();
        import_error(&path);
    }
    let mut lying = bytes.clone();
    lying[8..12].copy_from_slice(&4u32.to_le_bytes());
    std::fs::write(&path, &lying).unwrap();
    assert!(import_error(&path).contains("truncated"));
}

#[test]
fn json_that_is_not_gltf() {
    for text in [&b"{\"hello\": 1}"[..], b"[1, 2", b"\xff\xfe", b""] {
        assert!(import_error(&write("not.gltf", text)).contains("not a valid glTF"));
    }
}

#[test]
fn accessors_and_views_out_of_range() {
    let path = exported("range.gltf");
    edit_json(&path, |doc| doc["accessors"][0]["count"] = 1000.into());
    let message = import_error(&path);
    assert!(
        message.contains("mesh 0 (\"scene\"), primitive 0: accessor 0 (1000 elements"),
        "{message}"
    );
    assert!(
        message.contains("runs past the end of buffer view 0"),
        "{message}"
    );

    let path = exported("view.gltf");
    edit_json(&path, |doc| {
        doc["bufferViews"][4]["byteLength"] = 100_000.into()
    });
    let message = import_error(&path);
    assert!(message.contains("buffer view 4 (bytes"), "{message}");

    let path = exported("buffer.gltf");
    edit_json(&path, |doc| {
        doc["buffers"][0]["byteLength"] = 1_000_000.into()
    });
    assert!(import_error(&path).contains("fewer than its byteLength 1000000"));
}

#[test]
fn points_and_lines_are_skipped_and_counted_and_a_file_of_only_lines_has_no_triangles() {
    let path = exported("lines.gltf");
    edit_json(&path, |doc| {
        let mut lines = doc["meshes"][0]["primitives"][0].clone();
        lines["mode"] = 1.into();
        let mut points = lines.clone();
        points["mode"] = 0.into();
        let prims = doc["meshes"][0]["primitives"].as_array_mut().unwrap();
        prims.extend([lines.clone(), lines, points]);
    });
    let (mesh, warnings) = io::import_with_warnings(&path).unwrap();
    assert_eq!(mesh, boxes());
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(
        warnings[0].ends_with("skipped 2 primitives of mode LINES (only triangles are surfaces)"),
        "{warnings:?}"
    );
    assert!(
        warnings[1].contains("skipped 1 primitive of mode POINTS"),
        "{warnings:?}"
    );

    let only = exported("only-lines.gltf");
    edit_json(&only, |doc| {
        doc["meshes"][0]["primitives"][0]["mode"] = 3.into()
    });
    assert!(import_error(&only).ends_with("no triangles"));
}

#[test]
fn an_unknown_required_extension_is_refused_by_name() {
    let path = exported("draco.gltf");
    edit_json(&path, |doc| {
        doc["extensionsUsed"] =
            serde_json::json!(["KHR_draco_mesh_compression", "KHR_materials_unlit"]);
        doc["extensionsRequired"] =
            serde_json::json!(["KHR_draco_mesh_compression", "KHR_materials_unlit"]);
    });
    let message = import_error(&path);
    assert!(
        message.contains(
            "requires the glTF extension KHR_draco_mesh_compression, which sasra does not read"
        ),
        "{message}"
    );
    let shading = exported("unlit.gltf");
    edit_json(&shading, |doc| {
        doc["extensionsUsed"] = serde_json::json!(["KHR_materials_unlit"]);
        doc["extensionsRequired"] = serde_json::json!(["KHR_materials_unlit"]);
    });
    assert_eq!(io::import(&shading).unwrap(), boxes());
}

#[test]
fn labels_out_of_range() {
    let path = exported("labels.gltf");
    // Point _CLASS at the POSITION accessor: coordinates 0 and 1 are classes, but the normals
    // of a box include -1.
    edit_json(&path, |doc| {
        let attributes = &mut doc["meshes"][0]["primitives"][0]["attributes"];
        attributes["_CLASS"] = attributes["NORMAL"].clone();
    });
    let message = import_error(&path);
    assert!(
        message.contains("_CLASS has 3 components per element"),
        "{message}"
    );
}

#[test]
fn non_finite_positions() {
    let path = exported("nan.glb");
    let mut bytes = std::fs::read(&path).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let first_position = 20 + json_len + 8;
    bytes[first_position..first_position + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    std::fs::write(&path, &bytes).unwrap();
    assert!(
        import_error(&path).ends_with("triangle 0, vertex 0: position [NaN, 0, 0] is not finite")
    );

    let obj = write("nan.obj", b"v 0 0 0\nv 1 0 0\nv inf 1 0\nf 1 2 3\n");
    assert!(import_error(&obj).ends_with("nan.obj:3: vertex 3: position [inf, 1, 0] is not finite"));

    let ply = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
        property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
        0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n";
    assert!(import_error(&write("nan.ply", ply))
        .contains("vertex 2: position [0, NaN, 0] is not finite"));

    let mut mesh = boxes();
    mesh.triangles[5].v[2].y = f32::INFINITY;
    let err = io::export(&mesh, &temp_dir("nan-out").join("x.ply")).unwrap_err();
    let p = mesh.triangles[5].v[2];
    let expected = format!(
        "triangle 5, vertex 2: position [{}, inf, {}] is not finite",
        p.x, p.z
    );
    assert!(err.to_string().ends_with(&expected), "{err}");
}

#[test]
fn empty_meshes() {
    for ext in ["glb", "gltf", "obj", "ply"] {
        let err =
            io::export(&Mesh::new(), &temp_dir("empty").join(format!("e.{ext}"))).unwrap_err();
        assert!(err.to_string().ends_with("no triangles"), "{err}");
    }
    assert!(import_error(&write("empty.obj", b"# nothing\nv 0 0 0\n")).ends_with("no triangles"));
    let ply = b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n\
        property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
    assert!(import_error(&write("empty.ply", ply)).ends_with("no triangles"));
}

#[test]
fn missing_files_are_io_errors() {
    let dir = temp_dir("missing");
    for ext in ["glb", "gltf", "obj", "ply"] {
        let err = io::import(&dir.join(format!("absent.{ext}"))).unwrap_err();
        assert!(matches!(err, SceneError::Io { .. }), "{err:?}");
    }
    let path = exported("external.gltf");
    edit_json(&path, |doc| doc["buffers"][0]["uri"] = "absent.bin".into());
    let err = io::import(&path).unwrap_err();
    assert!(
        matches!(&err, SceneError::Io { path, .. } if path.ends_with("absent.bin")),
        "{err:?}"
    );
}

#[test]
fn unknown_extensions() {
    let path = temp_dir("ext").join("scene.stl");
    assert!(matches!(
        io::export(&boxes(), &path),
        Err(SceneError::UnsupportedFormat { .. })
    ));
    assert!(matches!(
        io::import(&path),
        Err(SceneError::UnsupportedFormat { .. })
    ));
}

#[test]
fn obj_errors_name_the_line() {
    let cases: [(&[u8], &str); 5] = [
        (
            b"v 0 0 0\nv 1 0 0\r\nv 0 1 0\n\nf 1 2 40\n",
            ":5: face index 40 out of range (3 vertices)",
        ),
        (
            b"v 0 0 0\nf 1 -2 1\n",
            ":2: face index -2 out of range (1 vertices)",
        ),
        (
            b"v 0 0 0\nf 1 0 1\n",
            ":2: face index 0 out of range (1 vertices)",
        ),
        (
            b"v 0 0 0\nf 1 1\n",
            ":2: face has 2 vertices; expected at least 3",
        ),
        (
            b"v 0 zero 0\n",
            ":1: vertex coordinate \"zero\" is not a number",
        ),
    ];
    for (text, expected) in cases {
        let path = write("bad.obj", text);
        let message = import_error(&path);
        assert_eq!(message, format!("{}{expected}", path.display()));
    }
}

#[test]
fn ply_errors_name_the_element_and_property() {
    let path = exported("cut.ply");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 1]).unwrap();
    assert!(import_error(&path).ends_with("face 11, property category_id: the file ends early"));

    let header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
        property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    let cases = [
        (
            "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
            "face 0: vertex index 3 out of range (3 vertices)",
        ),
        (
            "0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
            "face 0, property vertex_indices: the file ends early",
        ),
        (
            "0 0 0\n1 0 0\n0 one 0\n",
            "vertex 2, property y: \"one\" is not a number",
        ),
        (
            "0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
            "face 0 has 2 vertices; expected at least 3",
        ),
        (
            "0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n",
            "face 0, property vertex_indices: list length -3 is not a count",
        ),
    ];
    for (body, expected) in cases {
        let message = import_error(&write("bad.ply", format!("{header}{body}").as_bytes()));
        assert!(message.ends_with(expected), "{message}");
    }
    let no_xyz = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n";
    assert!(import_error(&write("noxyz.ply", no_xyz))
        .ends_with("element vertex has no scalar property y"));
    let message = import_error(&write(
        "header.ply",
        b"ply\nformat ascii 1.0\nelement vertex x\n",
    ));
    assert!(
        message.contains("header.ply:3: element vertex has count \"x\""),
        "{message}"
    );
}

#[test]
fn instance_ids_a_format_cannot_hold_are_refused() {
    let mut mesh = boxes();
    mesh.triangles[1].instance = (1 << 24) + 1;
    let err = io::export(&mesh, &temp_dir("big").join("x.glb")).unwrap_err();
    assert!(
        err.to_string().contains("triangle 1: instance id 16777217"),
        "{err}"
    );
    mesh.triangles[1].instance = u32::MAX;
    let err = io::export(&mesh, &temp_dir("big").join("x.ply")).unwrap_err();
    assert!(
        err.to_string()
            .contains("triangle 1: instance id 4294967295"),
        "{err}"
    );
    // OBJ names instances in text, so it holds any id.
    let path = temp_dir("big").join("x.obj");
    io::export(&mesh, &path).unwrap();
    assert_eq!(io::import(&path).unwrap(), mesh);
}

#[test]
fn ply_elements_that_could_hang_or_confuse() {
    let vertex = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
    let face = "element face 1\nproperty list uchar int vertex_indices\n";
    let body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    // A huge element whose records are empty must be skipped at once, not looped over.
    let empty = format!(
        "ply\nformat ascii 1.0\nelement junk 1000000000000\n{vertex}{face}end_header\n{body}"
    );
    assert_eq!(
        io::import(&write("junk.ply", empty.as_bytes()))
            .unwrap()
            .len(),
        1
    );
    let twice = format!("ply\nformat ascii 1.0\n{vertex}{vertex}{face}end_header\n{body}{body}");
    assert!(import_error(&write("twice.ply", twice.as_bytes()))
        .ends_with("more than one vertex element"));
}
