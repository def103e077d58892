//! Files written by other tools, with the triangles they hold worked out by hand.

use glam::Vec3;
use sasra_scene::{io, Class, Mesh, Triangle};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

fn temp_dir(name: &str) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("sasra-io-fg-{}-{n}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &std::path::Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn tri(v: [[f32; 3]; 3], class: Class, instance: u32, color: [u8; 3]) -> Triangle {
    Triangle {
        v: v.map(Vec3::from_array),
        class,
        instance,
        color,
    }
}

const PLANT: [u8; 3] = [0x8c, 0xa2, 0x52];

#[test]
fn foreign_obj() {
    let dir = temp_dir("obj");
    write(&dir, "scene.mtl", b"newmtl Material.001\nKd 0 0.5 0\n");
    let text = "# exported by some tool\r\n\
        mtllib scene.mtl missing.mtl\r\n\
        \r\n\
        v 0 0 0\r\n\
        v 1 0 0\r\n\
        v 1 1 0\r\n\
        v 0 1 0\r\n\
        vt 0 0\r\n\
        vn 0 0 1\r\n\
        usemtl plant\r\n\
        s off\r\n\
        f 1//1 2//1 3//1 4//1\r\n\
        g chair_01\r\n\
        usemtl Material.001\r\n\
        v 0 0 1 1 0 0 # red\r\n\
        v 1 0 1 0 1 0\r\n\
        v 1 1 1 0 0 1\r\n\
        f -3/1 -2/1 -1/1\r\n\
        v 2 2 2\r\n\
        f -1/1/1 -2/1/1 1/1/1\r\n\
        g 3_chair\r\n\
        o inst_9\r\n\
        f 8 7 4\r\n\
        usemtl 14_plant\r\n\
        f 1 3 4\r\n";
    let mesh = io::import(&write(&dir, "scene.obj", text.as_bytes())).unwrap();
    let (o, x, xy, y) = (
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    );
    let (z, xz, xyz, far) = (
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [2.0, 2.0, 2.0],
    );
    let kd = [0, 128, 0];
    let expected = vec![
        // The quad, fanned from its first corner; plant by mpcat40 name, palette colour.
        tri([o, x, xy], Class::PLANT, 0, PLANT),
        tri([o, xy, y], Class::PLANT, 0, PLANT),
        // Neither the group nor the material names a class: void, coloured by the first vertex.
        tri([z, xz, xyz], Class::VOID, 0, [255, 0, 0]),
        // No colour on vertex 8, the first: the material's Kd.
        tri([far, xyz, o], Class::VOID, 0, kd),
        // The group names a class now; the material still does not.
        tri([far, xyz, y], Class::CHAIR, 9, kd),
        tri([o, xy, y], Class::PLANT, 9, PLANT),
    ];
    assert_eq!(
        mesh,
        Mesh {
            triangles: expected
        }
    );
}

#[test]
fn ascii_ply_with_habitat_face_labels() {
    let text = "ply\n\
        format ascii 1.0\n\
        comment MP3D-style labels per face\n\
        element vertex 5\n\
        property float x\n\
        property float y\n\
        property float z\n\
        property float nx\n\
        property uchar red\n\
        property uchar green\n\
        property uchar blue\n\
        element material 1\n\
        property uchar shininess\n\
        element face 3\n\
        property list uchar int vertex_indices\n\
        property int object_id\n\
        property short category_id\n\
        property list uchar float texcoord\n\
        end_header\n\
        0 0 0 0.5 255 0 0\n\
        1 0 0 0.5 0 255 0\n\
        1 1 0 0.5 0 0 255\n\
        0 1 0 0.5 10 20 30\n\
        0 0 1 0.5 1 2 3\n\
        7\n\
        4 0 1 2 3 12 14 0\n\
        3 0 2 4 -1 57 2 0.5 0.5\n\
        3 4 3 2 5 3 0\n";
    let dir = temp_dir("ply");
    let mesh = io::import(&write(&dir, "semantic.ply", text.as_bytes())).unwrap();
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let expected = vec![
        tri([p[0], p[1], p[2]], Class::PLANT, 12, [255, 0, 0]),
        tri([p[0], p[2], p[3]], Class::PLANT, 12, [255, 0, 0]),
        // object_id -1 is no instance; category 57 is no mpcat40 class.
        tri([p[0], p[2], p[4]], Class::VOID, 0, [255, 0, 0]),
        tri([p[4], p[3], p[2]], Class::CHAIR, 5, [1, 2, 3]),
    ];
    assert_eq!(
        mesh,
        Mesh {
            triangles: expected
        }
    );
}

#[test]
fn big_endian_ply_with_odd_property_order_and_vertex_object_ids() {
    let mut b = b"ply\r\nformat binary_big_endian 1.0\r\n\
        element vertex 3\r\n\
        property double z\r\nproperty ushort objectId\r\nproperty float y\r\nproperty float x\r\n\
        element face 1\r\n\
        property uchar class\r\nproperty list ushort uint vertex_indices\r\n\
        property float red\r\nproperty float green\r\nproperty float blue\r\n\
        end_header\r\n"
        .to_vec();
    for (x, y, z, id) in [
        (0.5f32, 1.5f32, 2.5f64, 42u16),
        (1.0, 0.0, 0.0, 43),
        (0.0, 1.0, 0.0, 44),
    ] {
        b.extend(z.to_be_bytes());
        b.extend(id.to_be_bytes());
        b.extend(y.to_be_bytes());
        b.extend(x.to_be_bytes());
    }
    b.push(14);
    b.extend(3u16.to_be_bytes());
    [2u32, 1, 0].iter().for_each(|i| b.extend(i.to_be_bytes()));
    [1.0f32, 0.5, 0.0]
        .iter()
        .for_each(|c| b.extend(c.to_be_bytes()));
    let dir = temp_dir("ply-be");
    let mesh = io::import(&write(&dir, "be.ply", &b)).unwrap();
    let expected = tri(
        [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.5, 2.5]],
        Class::PLANT,
        44,
        [255, 128, 0],
    );
    assert_eq!(mesh.triangles, vec![expected]);
}

/// Exports one triangle to `.gltf` and lets the test edit its JSON.
fn edited_gltf(name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let path = temp_dir(name).join("scene.gltf");
    let mesh = Mesh {
        triangles: vec![tri(
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            Class::PLANT,
            3,
            [9, 8, 7],
        )],
    };
    io::export(&mesh, &path).unwrap();
    let mut doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    edit(&mut doc);
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    path
}

#[test]
fn gltf_strips_and_fans_become_triangles_wound_as_the_spec_says() {
    // Four vertices: a strip gives (0 1 2) and (2 1 3); a fan (1 2 0) and (2 3 0), glTF's
    // order for fans (v[i+1], v[i+2], v[0]).
    let positions = [
        0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0,
    ];
    let bytes: Vec<u8> = positions.iter().flat_map(|f| f.to_le_bytes()).collect();
    let quad = |mode: u32| {
        let path = edited_gltf(&format!("mode-{mode}"), |doc| {
            doc["buffers"] = serde_json::json!([{ "byteLength": bytes.len(), "uri": "quad.bin" }]);
            doc["bufferViews"] = serde_json::json!([{ "buffer": 0, "byteLength": bytes.len() }]);
            doc["accessors"] = serde_json::json!([{
                "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0],
            }]);
            doc["meshes"][0]["primitives"] = serde_json::json!([{
                "attributes": { "POSITION": 0 }, "mode": mode,
            }]);
        });
        std::fs::write(path.with_file_name("quad.bin"), &bytes).unwrap();
        path
    };
    let corners = |mode| -> Vec<[[f32; 3]; 3]> {
        io::import(&quad(mode))
            .unwrap()
            .triangles
            .iter()
            .map(|t| t.v.map(|p| p.to_array()))
            .collect()
    };
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    assert_eq!(corners(5), vec![[p[0], p[1], p[2]], [p[2], p[1], p[3]]]);
    assert_eq!(corners(6), vec![[p[1], p[2], p[0]], [p[2], p[3], p[0]]]);
    // The strip's swapped odd triangle keeps the +z normal of its counter-clockwise first.
    for t in io::import(&quad(5)).unwrap().triangles {
        assert!(t.normal().z > 0.0, "{t:?}");
    }
}

#[test]
fn gltf_node_transforms_are_applied() {
    let path = edited_gltf("transform", |doc| {
        doc["nodes"] = serde_json::json!([
            { "children": [1], "translation": [10.0, 0.0, 0.0] },
            { "mesh": 0, "translation": [1.0, 2.0, 3.0], "scale": [2.0, 2.0, 2.0] },
        ]);
    });
    let mesh = io::import(&path).unwrap();
    // world = T(10,0,0) * T(1,2,3) * S(2): p -> 2p + (11, 2, 3).
    let expected = tri(
        [[11.0, 2.0, 3.0], [13.0, 2.0, 3.0], [11.0, 4.0, 3.0]],
        Class::PLANT,
        3,
        [9, 8, 7],
    );
    assert_eq!(mesh.triangles, vec![expected]);
}

#[test]
fn gltf_mirroring_keeps_faces_counter_clockwise() {
    let path = edited_gltf("mirror", |doc| {
        doc["nodes"][0]["scale"] = serde_json::json!([-1.0, 1.0, 1.0])
    });
    let t = io::import(&path).unwrap().triangles[0];
    assert_eq!(
        t.v.map(|p| p.to_array()),
        [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]
    );
    assert!(t.normal().z > 0.0, "{t:?}");
}

#[test]
fn gltf_labels_fall_back_to_material_then_extras() {
    let strip = |doc: &mut serde_json::Value| {
        let attributes = doc["meshes"][0]["primitives"][0]["attributes"]
            .as_object_mut()
            .unwrap();
        ["_CLASS", "_INSTANCE", "COLOR_0"].iter().for_each(|a| {
            attributes.remove(*a);
        });
    };
    let by_material = io::import(&edited_gltf("material", strip))
        .unwrap()
        .triangles[0];
    assert_eq!(
        (by_material.class, by_material.instance, by_material.color),
        // Our materials are white so that viewers show COLOR_0 unchanged.
        (Class::PLANT, 0, [255, 255, 255])
    );

    let by_extras = edited_gltf("extras", |doc| {
        strip(doc);
        doc["materials"][0]["name"] = "Material.003".into();
        doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] =
            serde_json::json!([1.0, 0.0, 0.0, 1.0]);
    });
    let t = io::import(&by_extras).unwrap().triangles[0];
    assert_eq!((t.class, t.color), (Class::PLANT, [255, 0, 0]));

    let unlabelled = edited_gltf("void", |doc| {
        strip(doc);
        doc["meshes"][0]["primitives"][0]
            .as_object_mut()
            .unwrap()
            .remove("extras");
        doc["meshes"][0]["primitives"][0]
            .as_object_mut()
            .unwrap()
            .remove("material");
    });
    let t = io::import(&unlabelled).unwrap().triangles[0];
    assert_eq!((t.class, t.color), (Class::VOID, Class::VOID.color()));
}

#[test]
fn indexed_gltf_with_an_external_buffer() {
    let dir = temp_dir("external");
    let mut bin = Vec::new();
    for p in [
        [0.0f32, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 0.0, -2.0],
        [0.0, 0.0, -2.0],
    ] {
        p.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    [0u16, 1, 2, 0, 2, 3]
        .iter()
        .for_each(|i| bin.extend(i.to_le_bytes()));
    write(&dir, "quad data.bin", &bin);
    let doc = serde_json::json!({
        "asset": { "version": "2.0" },
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1, "material": 0 }] }],
        "materials": [{ "name": "class_3_chair" }],
        "buffers": [{ "uri": "quad%20data.bin", "byteLength": 60 }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 48, "byteLength": 12 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
              "min": [0.0, 0.0, -2.0], "max": [2.0, 0.0, 0.0] },
            { "bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR" }
        ]
    });
    let path = write(&dir, "quad.gltf", &serde_json::to_vec(&doc).unwrap());
    let mesh = io::import(&path).unwrap();
    let (a, b, c, d) = (
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 0.0, -2.0],
        [0.0, 0.0, -2.0],
    );
    // An explicit material without a colour is white by the glTF spec.
    let white = [255, 255, 255];
    let expected = vec![
        tri([a, b, c], Class::CHAIR, 0, white),
        tri([a, c, d], Class::CHAIR, 0, white),
    ];
    assert_eq!(mesh.triangles, expected);
}
