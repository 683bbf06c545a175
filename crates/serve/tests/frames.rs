//! The frame decoder and request parser under 10⁵ generated inputs: mutated valid frames (bytes
//! flipped, cut, inserted, repeated) and random msgpack documents built from the keys and types
//! a request uses. Every input must give an answer or an error — no panic, no non-finite action.

mod common;

use rmpv::Value;
use serve::wire;

/// A small seeded generator (splitmix64), so that a failure replays.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn ndarray(data: Vec<u8>, dtype: &str, shape: Vec<Value>) -> Value {
    Value::Map(vec![
        (Value::Binary(b"__ndarray__".to_vec()), Value::Boolean(true)),
        (Value::Binary(b"data".to_vec()), Value::Binary(data)),
        (Value::Binary(b"dtype".to_vec()), Value::String(dtype.into())),
        (Value::Binary(b"shape".to_vec()), Value::Array(shape)),
    ])
}

/// A random value of the kinds a request holds, some of them right.
fn value(rng: &mut Rng, depth: usize) -> Value {
    let floats = [0.0, -1.5, 3e38, f64::NAN, f64::INFINITY, 1e-310, 0.25];
    match rng.below(if depth > 3 { 7 } else { 10 }) {
        0 => Value::Nil,
        1 => Value::Boolean(rng.below(2) == 0),
        2 => Value::from(rng.next() as i64),
        3 => Value::F64(floats[rng.below(floats.len())]),
        4 => Value::String(["wipe firmly", "", "a bit more gently", "\u{1b}[2J", "ü"][rng.below(5)].into()),
        5 => Value::Binary((0..rng.below(40)).map(|_| rng.next() as u8).collect()),
        6 => {
            let dims = [0usize, 1, 3, 6, 7, 8, 1 << 20][rng.below(7)];
            let dtype = ["<f4", "<f8", ">f4", "|u1", "<i8", "<c8", "|O", "f4", ""][rng.below(9)];
            let len = [dims * 4, dims * 8, dims, 0, 3][rng.below(5)].min(4096);
            let mut shape = vec![Value::from(dims as u64)];
            if rng.below(4) == 0 {
                shape.insert(0, Value::from(1u64));
            }
            if rng.below(8) == 0 {
                shape.push(Value::from(-1i64));
            }
            ndarray((0..len).map(|_| rng.next() as u8).collect(), dtype, shape)
        }
        7 => Value::Array((0..rng.below(9)).map(|_| value(rng, depth + 1)).collect()),
        8 => {
            let n = rng.below(5);
            Value::Map((0..n).map(|_| (key(rng), value(rng, depth + 1))).collect())
        }
        _ => ndarray(f32s(&[0.1; 7]), "<f4", vec![Value::from(7u64)]),
    }
}

fn key(rng: &mut Rng) -> Value {
    let keys = [
        "observation.state",
        "observation/tactile",
        "observation.tactile",
        "prompt",
        "z",
        "reset",
        "__ctrl__",
        "__ndarray__",
        "extra",
    ];
    let k = keys[rng.below(keys.len())];
    if rng.below(2) == 0 {
        Value::String(k.into())
    } else {
        Value::Binary(k.as_bytes().to_vec())
    }
}

#[test]
fn a_hundred_thousand_generated_frames_give_answers_or_errors_never_a_panic() {
    let shared = common::shared();
    let mut session = serve::Session::new("fuzz".into(), shared.clone());
    let mut rng = Rng(0x7ac5_7e1e);
    let good = wire::encode(&wire::map(vec![
        ("observation.state", ndarray(f32s(&[0.1; 7]), "<f4", vec![Value::from(7u64)])),
        ("observation.tactile", ndarray(f32s(&[0.0; 3]), "<f4", vec![Value::from(3u64)])),
        ("z", Value::F64(0.1)),
    ]));
    let (mut answered, mut refused) = (0u32, 0u32);
    for i in 0..100_000u32 {
        let bytes = if i % 2 == 0 {
            // A mutated valid frame.
            let mut b = good.clone();
            for _ in 0..1 + rng.below(4) {
                match rng.below(4) {
                    0 if !b.is_empty() => {
                        let at = rng.below(b.len());
                        b[at] ^= 1 << rng.below(8);
                    }
                    1 => b.truncate(rng.below(b.len() + 1)),
                    2 => {
                        let at = rng.below(b.len() + 1);
                        b.insert(at, rng.next() as u8);
                    }
                    _ => {
                        let at = rng.below(b.len() + 1);
                        let piece: Vec<u8> = b[at..].iter().take(8).copied().collect();
                        b.splice(at..at, piece);
                    }
                }
            }
            b
        } else {
            let n = rng.below(5);
            wire::encode(&Value::Map((0..n).map(|_| (key(&mut rng), value(&mut rng, 0))).collect()))
        };
        let result = wire::decode(&bytes)
            .and_then(|v| serve::Request::parse(&v, &shared))
            .map_err(|e| e.0)
            .and_then(|r| session.handle(r));
        match result {
            Ok(v) => {
                answered += 1;
                let entries = wire::entries(&v, "reply").unwrap();
                if let Some((_, a)) = entries.iter().find(|(k, _)| k == "actions") {
                    let (values, _) = wire::numbers(a, "actions").expect("actions are finite numbers");
                    assert_eq!(values.len(), 7);
                }
            }
            Err(e) => {
                refused += 1;
                assert!(!e.is_empty());
            }
        }
        // A long episode is restarted now and then, as a robot would.
        if session.steps() > 300 {
            session = serve::Session::new("fuzz".into(), shared.clone());
        }
    }
    assert!(answered > 1000 && refused > 1000, "{answered} answered, {refused} refused");
}
