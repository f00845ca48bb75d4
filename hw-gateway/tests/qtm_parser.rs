//! The QTM packet parser on byte vectors built here by hand from the protocol's layouts.

use hw_gateway::qtm::packet::{parse, Packet, ParseError};

fn le32(v: u32) -> [u8; 4] {
    v.to_le_bytes()
}

fn packet(kind: u32, body: &[u8]) -> Vec<u8> {
    let mut v = Vec::new();
    v.extend(le32((8 + body.len()) as u32));
    v.extend(le32(kind));
    v.extend(body);
    v
}

/// A 6-DOF component: header, body count, drop and out-of-sync rates, then floats per body.
fn component(kind: u32, bodies: &[Vec<f32>]) -> Vec<u8> {
    let per: usize = bodies.first().map(|b| b.len() * 4).unwrap_or(0);
    let mut c = Vec::new();
    c.extend(le32((16 + per * bodies.len()) as u32));
    c.extend(le32(kind));
    c.extend(le32(bodies.len() as u32));
    c.extend(7u16.to_le_bytes());
    c.extend(3u16.to_le_bytes());
    for b in bodies {
        for f in b {
            c.extend(f.to_le_bytes());
        }
    }
    c
}

fn data(timestamp: u64, frame: u32, components: &[Vec<u8>]) -> Vec<u8> {
    let mut body = Vec::new();
    body.extend(timestamp.to_le_bytes());
    body.extend(le32(frame));
    body.extend(le32(components.len() as u32));
    for c in components {
        body.extend(c);
    }
    packet(3, &body)
}

fn frame(p: Vec<u8>) -> hw_gateway::qtm::packet::DataFrame {
    match parse(&p).unwrap() {
        Packet::Data(d) => d,
        other => panic!("{other:?}"),
    }
}

const ROT: [f32; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

#[test]
fn each_six_d_component_type() {
    let pos = [100.0f32, -200.0, 50.0];
    let six_d: Vec<f32> = pos.iter().chain(&ROT).copied().collect();
    let six_d_res: Vec<f32> = six_d.iter().copied().chain([0.25]).collect();
    let euler: Vec<f32> = pos.iter().copied().chain([1.0, 2.0, 3.0]).collect();
    let euler_res: Vec<f32> = euler.iter().copied().chain([0.5]).collect();
    for (kind, body, stride) in [
        (5u32, &six_d, 48usize),
        (11, &six_d_res, 52),
        (6, &euler, 24),
        (12, &euler_res, 28),
    ] {
        assert_eq!(body.len() * 4, stride);
        let d = frame(data(
            123_456,
            42,
            &[component(kind, &[body.clone(), body.clone()])],
        ));
        assert_eq!((d.timestamp_us, d.frame_number), (123_456, 42));
        let c = &d.six_d[0];
        assert_eq!(
            (
                c.kind,
                c.drop_rate_permille,
                c.out_of_sync_permille,
                c.bodies.len()
            ),
            (kind, 7, 3, 2)
        );
        let b = c.bodies[1];
        assert_eq!(b.position_mm, pos);
        assert_eq!(b.rotation.is_some(), kind == 5 || kind == 11);
        assert_eq!(
            b.euler_deg,
            if kind == 6 || kind == 12 {
                Some([1.0, 2.0, 3.0])
            } else {
                None
            }
        );
        assert_eq!(b.residual.is_some(), kind == 11 || kind == 12);
        assert!(b.is_seen());
    }
    // One body, 6D Euler only: component 40 B, packet 64 B (the reference's example).
    let p = data(
        0,
        1,
        std::slice::from_ref(&component(6, std::slice::from_ref(&euler))),
    );
    assert_eq!(p.len(), 64);
}

#[test]
fn multi_component_packets_unknown_types_and_nan_bodies() {
    let six_d: Vec<f32> = [1.0f32, 2.0, 3.0].iter().chain(&ROT).copied().collect();
    let unseen: Vec<f32> = vec![f32::NAN; 12];
    // All-ones bits (0xFFFFFFFF) are NaN too, as some QTM versions send.
    let ones: Vec<f32> = vec![f32::from_bits(0xFFFF_FFFF); 12];
    let mut unknown = Vec::new();
    unknown.extend(le32(8 + 5));
    unknown.extend(le32(99));
    unknown.extend([1, 2, 3, 4, 5]);
    let d = frame(data(
        5,
        6,
        &[
            unknown.clone(),
            component(5, &[six_d, unseen, ones]),
            component(6, &[vec![0.0; 6]]),
        ],
    ));
    assert_eq!(d.skipped, vec![(99, 13)]);
    assert_eq!(d.six_d.len(), 2);
    let bodies = &d.six_d[0].bodies;
    assert!(bodies[0].is_seen() && !bodies[1].is_seen() && !bodies[2].is_seen());
}

#[test]
fn split_frames_parse_as_two_packets_with_the_same_frame_number() {
    let six_d: Vec<f32> = [1.0f32, 2.0, 3.0].iter().chain(&ROT).copied().collect();
    let a = frame(data(10, 77, &[component(5, std::slice::from_ref(&six_d))]));
    let b = frame(data(10, 77, &[component(6, &[vec![1.0; 6]])]));
    assert_eq!(a.frame_number, b.frame_number);
    assert_eq!((a.six_d[0].kind, b.six_d[0].kind), (5, 6));
}

#[test]
fn truncated_oversized_and_inconsistent_packets_are_errors() {
    let six_d: Vec<f32> = [1.0f32, 2.0, 3.0].iter().chain(&ROT).copied().collect();
    let good = data(1, 2, &[component(5, &[six_d])]);
    // Every truncation is an error, never a panic.
    for cut in 0..good.len() {
        assert!(parse(&good[..cut]).is_err(), "cut at {cut}");
    }
    // Extra bytes after the stated size.
    let mut long = good.clone();
    long.push(0);
    assert_eq!(
        parse(&long),
        Err(ParseError::SizeMismatch {
            said: good.len(),
            got: good.len() + 1
        })
    );
    // Header claims far more than the maximum.
    let mut huge = good.clone();
    huge[0..4].copy_from_slice(&le32(0x7fff_ffff));
    assert!(matches!(parse(&huge), Err(ParseError::BadSize(_))));
    // A component longer than the packet.
    let mut over = good.clone();
    over[24..28].copy_from_slice(&le32(10_000));
    assert!(matches!(
        parse(&over),
        Err(ParseError::ComponentOverrun { .. })
    ));
    // A body count the component cannot hold.
    let mut bodies = good.clone();
    bodies[32..36].copy_from_slice(&le32(1_000_000));
    assert!(matches!(
        parse(&bodies),
        Err(ParseError::BodiesOverrun { .. })
    ));
    // A component count larger than the components present.
    let mut count = good;
    count[20..24].copy_from_slice(&le32(3));
    assert!(matches!(
        parse(&count),
        Err(ParseError::ComponentOverrun { .. })
    ));
}

#[test]
fn events_commands_errors_and_no_more_data() {
    assert_eq!(parse(&packet(6, &[4])), Ok(Packet::Event(4)));
    assert_eq!(parse(&packet(6, &[])), Err(ParseError::EmptyEvent));
    assert_eq!(parse(&packet(4, &[])), Ok(Packet::NoMoreData));
    assert_eq!(
        parse(&packet(1, b"Version set to 1.25\0")),
        Ok(Packet::Command("Version set to 1.25".into()))
    );
    assert_eq!(
        parse(&packet(0, b"Parse Error\0")),
        Ok(Packet::Error("Parse Error".into()))
    );
    assert_eq!(
        parse(&packet(2, b"<xml/>\0")),
        Ok(Packet::Xml("<xml/>".into()))
    );
    assert_eq!(parse(&packet(42, &[])), Err(ParseError::UnknownType(42)));
}

#[test]
fn random_bytes_never_panic() {
    let mut x: u64 = 0x1234_5678;
    for _ in 0..20_000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let len = (x % 200) as usize;
        let mut b: Vec<u8> = (0..len).map(|i| (x >> (i % 56)) as u8).collect();
        if len >= 8 {
            // Often a consistent size, so the parser gets past the header.
            b[0..4].copy_from_slice(&le32(len as u32));
            b[4..8].copy_from_slice(&le32((x % 8) as u32));
        }
        let _ = parse(&b);
    }
}

#[test]
fn the_receive_paths_allocation_free_parse_agrees_with_the_full_parse() {
    use hw_gateway::qtm::packet::find_body;
    let six_d: Vec<f32> = [1.0f32, 2.0, 3.0].iter().chain(&ROT).copied().collect();
    let other: Vec<f32> = [4.0f32, 5.0, 6.0].iter().chain(&ROT).copied().collect();
    let mut unknown = Vec::new();
    unknown.extend(le32(8 + 3));
    unknown.extend(le32(99));
    unknown.extend([0, 0, 0]);
    let p = data(777, 9, &[unknown, component(5, &[six_d, other])]);
    let full = frame(p.clone());
    for i in 0..2 {
        let got = find_body(&p, i).unwrap().unwrap();
        assert_eq!((got.timestamp_us, got.frame_number), (777, 9));
        assert_eq!(got.body, full.six_d[0].bodies[i]);
    }
    assert_eq!(find_body(&p, 2).unwrap(), None);
    assert_eq!(find_body(&packet(6, &[4]), 0).unwrap(), None);
    for cut in 0..p.len() {
        assert!(find_body(&p[..cut], 0).is_err(), "cut at {cut}");
    }
    let mut x: u64 = 99;
    for _ in 0..20_000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let len = (x % 150) as usize;
        let mut b: Vec<u8> = (0..len).map(|i| (x >> (i % 50)) as u8).collect();
        if len >= 8 {
            b[0..4].copy_from_slice(&le32(len as u32));
            b[4..8].copy_from_slice(&le32(3));
        }
        let _ = find_body(&b, (x % 3) as usize);
    }
}

#[test]
fn several_6d_components_are_read_by_type_not_by_order() {
    use hw_gateway::qtm::packet::find_body;
    // A 6DEuler component first (its own numbers), then the 6D one the pose pipeline wants.
    let euler: Vec<f32> = vec![7.0, 8.0, 9.0, 10.0, 20.0, 30.0];
    let six_d: Vec<f32> = [1.0f32, 2.0, 3.0].iter().chain(&ROT).copied().collect();
    let p = data(5, 1, &[component(6, &[euler]), component(5, &[six_d])]);
    let got = find_body(&p, 0).unwrap().unwrap();
    assert_eq!(
        got.body.position_mm,
        [1.0, 2.0, 3.0],
        "the rotation-matrix component wins"
    );
    assert!(got.body.rotation.is_some());
}
