//! The bytes on the socket: msgpack with openpi's numpy encoding. An array travels as a map with
//! *binary* keys `__ndarray__` (true), `data` (raw little- or big-endian bytes, C order), `dtype`
//! (numpy's `dtype.str`, e.g. `"<f4"`) and `shape`; a numpy scalar as `__npgeneric__`, `data`,
//! `dtype`. Nothing here can carry code: no pickle, no extension types.

use rmpv::Value;

/// Largest number of elements an array may hold (a state or tactile vector is far smaller).
pub const MAX_ELEMENTS: usize = 65_536;
/// Deepest nesting of maps and arrays a frame may have.
pub const MAX_DEPTH: usize = 16;

/// What is wrong with a frame, in words a robot integrator can act on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct WireError(pub String);

fn err(m: impl Into<String>) -> WireError {
    WireError(m.into())
}

/// Decodes one frame; trailing bytes after the value are an error.
pub fn decode(bytes: &[u8]) -> Result<Value, WireError> {
    let mut rd = bytes;
    let v = rmpv::decode::read_value_with_max_depth(&mut rd, MAX_DEPTH)
        .map_err(|e| err(format!("not a msgpack value: {e}")))?;
    if !rd.is_empty() {
        return Err(err(format!("{} bytes after the msgpack value", rd.len())));
    }
    Ok(v)
}

pub fn encode(v: &Value) -> Vec<u8> {
    let mut out = Vec::new();
    // Writing into a Vec cannot fail.
    let _ = rmpv::encode::write_value(&mut out, v);
    out
}

/// A key as bytes, whether the peer packed it as str or bin.
fn key_bytes(k: &Value) -> Option<&[u8]> {
    match k {
        Value::String(s) => Some(s.as_bytes()),
        Value::Binary(b) => Some(b),
        _ => None,
    }
}

/// The entries of a map, keyed by their text (str or bin keys); anything else is an error.
pub fn entries<'a>(v: &'a Value, what: &str) -> Result<Vec<(String, &'a Value)>, WireError> {
    let Value::Map(m) = v else {
        return Err(err(format!("{what} must be a map, got {}", kind(v))));
    };
    m.iter()
        .map(|(k, v)| match key_bytes(k).map(std::str::from_utf8) {
            Some(Ok(s)) => Ok((s.to_string(), v)),
            _ => Err(err(format!("{what} has a key that is not text: {}", kind(k)))),
        })
        .collect()
}

/// What a value is, for error messages.
pub fn kind(v: &Value) -> &'static str {
    match v {
        Value::Nil => "nil",
        Value::Boolean(_) => "a boolean",
        Value::Integer(_) => "an integer",
        Value::F32(_) | Value::F64(_) => "a float",
        Value::String(_) => "a string",
        Value::Binary(_) => "bytes",
        Value::Array(_) => "a list",
        Value::Map(_) => "a map",
        Value::Ext(..) => "an extension value",
    }
}

fn get<'a>(map: &'a [(String, &'a Value)], key: &str) -> Option<&'a Value> {
    map.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
}

/// A number vector from a numpy array (float16/32/64, integer or bool dtypes, either byte order), a numpy
/// scalar, a list of numbers or a plain number, with its shape. Every value must be finite.
pub fn numbers(v: &Value, field: &str) -> Result<(Vec<f64>, Vec<usize>), WireError> {
    let out = match v {
        Value::Map(_) => {
            let m = entries(v, field)?;
            if get(&m, "__ndarray__").is_some() {
                ndarray(&m, field)?
            } else if get(&m, "__npgeneric__").is_some() {
                let data = get(&m, "data").ok_or_else(|| err(format!("{field}: numpy scalar without data")))?;
                (vec![scalar(data, field)?], vec![])
            } else {
                return Err(err(format!("{field} must be a numpy array or numbers, got a map")));
            }
        }
        Value::Array(items) => {
            if items.len() > MAX_ELEMENTS {
                return Err(err(format!("{field}: {} values, at most {MAX_ELEMENTS}", items.len())));
            }
            let vals = items.iter().map(|x| scalar(x, field)).collect::<Result<Vec<_>, _>>()?;
            let n = vals.len();
            (vals, vec![n])
        }
        other => (vec![scalar(other, field)?], vec![]),
    };
    if let Some((i, x)) = out.0.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(err(format!("{field}[{i}] is {x}: values must be finite")));
    }
    Ok(out)
}

fn scalar(v: &Value, field: &str) -> Result<f64, WireError> {
    match v {
        Value::F64(x) => Ok(*x),
        Value::F32(x) => Ok(*x as f64),
        Value::Integer(i) => i.as_f64().ok_or_else(|| err(format!("{field}: integer out of range"))),
        other => Err(err(format!("{field} must hold numbers, got {}", kind(other)))),
    }
}

fn ndarray(m: &[(String, &Value)], field: &str) -> Result<(Vec<f64>, Vec<usize>), WireError> {
    let dtype = match get(m, "dtype") {
        Some(Value::String(s)) => s.as_str().unwrap_or("").to_string(),
        Some(Value::Binary(b)) => String::from_utf8_lossy(b).into_owned(),
        _ => return Err(err(format!("{field}: numpy array without a dtype"))),
    };
    let shape: Vec<usize> = match get(m, "shape") {
        Some(Value::Array(d)) => d
            .iter()
            .map(|x| x.as_u64().and_then(|u| usize::try_from(u).ok()))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| err(format!("{field}: shape must be a list of sizes")))?,
        _ => return Err(err(format!("{field}: numpy array without a shape"))),
    };
    if shape.len() > 4 {
        return Err(err(format!("{field}: {} dimensions, at most 4", shape.len())));
    }
    let count = shape.iter().try_fold(1usize, |a, &d| a.checked_mul(d)).filter(|&n| n <= MAX_ELEMENTS);
    let count = count.ok_or_else(|| err(format!("{field}: shape {shape:?} holds more than {MAX_ELEMENTS} values")))?;
    let data = match get(m, "data") {
        Some(Value::Binary(b)) => b.as_slice(),
        _ => return Err(err(format!("{field}: numpy array without its data bytes"))),
    };
    let (little, code) = match dtype.as_bytes() {
        [b'<' | b'|' | b'=', rest @ ..] => (true, rest),
        [b'>', rest @ ..] => (false, rest),
        _ => return Err(err(format!("{field}: dtype '{dtype}' is not understood"))),
    };
    let size = match code {
        b"f4" | b"i4" | b"u4" => 4,
        b"f8" | b"i8" | b"u8" => 8,
        b"f2" | b"i2" | b"u2" => 2,
        b"i1" | b"u1" | b"b1" => 1,
        _ => {
            return Err(err(format!(
                "{field}: dtype '{dtype}' is not supported (float16, float32, float64, an integer type or bool)"
            )))
        }
    };
    if data.len() != count * size {
        return Err(err(format!(
            "{field}: {} data bytes for shape {shape:?} of {dtype} ({} expected)",
            data.len(),
            count * size
        )));
    }
    let word = |c: &[u8]| -> [u8; 8] {
        let mut w = [0u8; 8];
        if little {
            w[..c.len()].copy_from_slice(c);
        } else {
            for (i, b) in c.iter().rev().enumerate() {
                w[i] = *b;
            }
        }
        w
    };
    let values = data
        .chunks_exact(size)
        .map(|c| {
            let w = word(c);
            match code {
                b"f4" => f32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
                b"f8" => f64::from_le_bytes(w),
                b"f2" => half_to_f64(u16::from_le_bytes([w[0], w[1]])),
                b"b1" => f64::from(u8::from(w[0] != 0)),
                b"i1" => w[0] as i8 as f64,
                b"u1" => w[0] as f64,
                b"i2" => i16::from_le_bytes([w[0], w[1]]) as f64,
                b"u2" => u16::from_le_bytes([w[0], w[1]]) as f64,
                b"i4" => i32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
                b"u4" => u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
                b"i8" => i64::from_le_bytes(w) as f64,
                _ => u64::from_le_bytes(w) as f64,
            }
        })
        .collect();
    Ok((values, shape))
}

/// A numpy array of float64 (`<f8`) as openpi-client decodes it.
pub fn ndarray_f64(values: &[f64], shape: &[usize]) -> Value {
    let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    Value::Map(vec![
        (Value::Binary(b"__ndarray__".to_vec()), Value::Boolean(true)),
        (Value::Binary(b"data".to_vec()), Value::Binary(data)),
        (Value::Binary(b"dtype".to_vec()), Value::String("<f8".into())),
        (Value::Binary(b"shape".to_vec()), Value::Array(shape.iter().map(|&d| Value::from(d as u64)).collect())),
    ])
}

/// A numpy array of float32 (`<f4`).
pub fn ndarray_f32(values: &[f64], shape: &[usize]) -> Value {
    let data: Vec<u8> = values.iter().flat_map(|&v| (v as f32).to_le_bytes()).collect();
    Value::Map(vec![
        (Value::Binary(b"__ndarray__".to_vec()), Value::Boolean(true)),
        (Value::Binary(b"data".to_vec()), Value::Binary(data)),
        (Value::Binary(b"dtype".to_vec()), Value::String("<f4".into())),
        (Value::Binary(b"shape".to_vec()), Value::Array(shape.iter().map(|&d| Value::from(d as u64)).collect())),
    ])
}

/// A JSON document as msgpack (objects become maps with text keys).
pub fn from_json(v: &serde_json::Value) -> Value {
    match v {
        serde_json::Value::Null => Value::Nil,
        serde_json::Value::Bool(b) => Value::Boolean(*b),
        serde_json::Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => Value::from(i),
            (_, Some(u)) => Value::from(u),
            _ => Value::F64(n.as_f64().unwrap_or(f64::NAN)),
        },
        serde_json::Value::String(s) => Value::String(s.as_str().into()),
        serde_json::Value::Array(a) => Value::Array(a.iter().map(from_json).collect()),
        serde_json::Value::Object(o) => {
            Value::Map(o.iter().map(|(k, v)| (Value::String(k.as_str().into()), from_json(v))).collect())
        }
    }
}

/// A msgpack value as JSON, for logs and the Rust client's callers (arrays become lists).
pub fn to_json(v: &Value) -> serde_json::Value {
    match v {
        Value::Nil => serde_json::Value::Null,
        Value::Boolean(b) => (*b).into(),
        Value::Integer(i) => i.as_i64().map(Into::into).or(i.as_u64().map(Into::into)).unwrap_or_default(),
        Value::F32(x) => (*x as f64).into(),
        Value::F64(x) => (*x).into(),
        Value::String(s) => s.as_str().unwrap_or("").into(),
        Value::Binary(b) => serde_json::Value::String(format!("<{} bytes>", b.len())),
        Value::Array(a) => a.iter().map(to_json).collect(),
        Value::Map(_) => match numbers(v, "value") {
            Ok((vals, _)) => vals.into_iter().map(serde_json::Value::from).collect(),
            Err(_) => serde_json::Value::Object(
                entries(v, "value").unwrap_or_default().into_iter().map(|(k, v)| (k, to_json(v))).collect(),
            ),
        },
        Value::Ext(..) => serde_json::Value::Null,
    }
}

/// An IEEE 754 half-precision value (numpy's float16), exactly as a double.
fn half_to_f64(h: u16) -> f64 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = i32::from((h >> 10) & 0x1f);
    let fraction = f64::from(h & 0x3ff);
    sign * match exponent {
        0 => fraction * 2f64.powi(-24),
        0x1f if fraction == 0.0 => f64::INFINITY,
        0x1f => f64::NAN,
        e => (1.0 + fraction / 1024.0) * 2f64.powi(e - 15),
    }
}

/// A map with text keys.
pub fn map(entries: Vec<(&str, Value)>) -> Value {
    Value::Map(entries.into_iter().map(|(k, v)| (Value::String(k.into()), v)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrays_round_trip_in_both_precisions_and_byte_orders() {
        let v = ndarray_f64(&[1.5, -2.25, 1e-300], &[1, 3]);
        let (vals, shape) = numbers(&decode(&encode(&v)).unwrap(), "a").unwrap();
        assert_eq!((vals, shape), (vec![1.5, -2.25, 1e-300], vec![1, 3]));
        let v = ndarray_f32(&[0.1], &[1]);
        assert_eq!(numbers(&v, "a").unwrap().0, vec![0.1f32 as f64]);
        // Big-endian float64, as numpy writes '>f8'.
        let mut m = match ndarray_f64(&[3.0], &[1]) {
            Value::Map(m) => m,
            _ => unreachable!(),
        };
        m[1].1 = Value::Binary(3.0f64.to_be_bytes().to_vec());
        m[2].1 = Value::String(">f8".into());
        assert_eq!(numbers(&Value::Map(m.clone()), "a").unwrap().0, vec![3.0]);
        // float16 (1.0, -2.5, 65504, the smallest subnormal 2^-24, in both byte orders) and bool.
        let halves: [u16; 4] = [0x3c00, 0xc100, 0x7bff, 0x0001];
        for (dtype, bytes) in [
            ("<f2", halves.iter().flat_map(|h| h.to_le_bytes()).collect::<Vec<u8>>()),
            (">f2", halves.iter().flat_map(|h| h.to_be_bytes()).collect()),
        ] {
            m[1].1 = Value::Binary(bytes);
            m[2].1 = Value::String(dtype.into());
            m[3].1 = Value::Array(vec![Value::from(4u64)]);
            assert_eq!(numbers(&Value::Map(m.clone()), "a").unwrap().0, vec![1.0, -2.5, 65504.0, 2f64.powi(-24)]);
        }
        m[1].1 = Value::Binary(vec![1, 0, 7]);
        m[2].1 = Value::String("|b1".into());
        m[3].1 = Value::Array(vec![Value::from(3u64)]);
        assert_eq!(numbers(&Value::Map(m.clone()), "a").unwrap().0, vec![1.0, 0.0, 1.0]);
        // A float16 infinity or NaN is refused like any other non-finite value.
        m[1].1 = Value::Binary(0x7c00u16.to_le_bytes().to_vec());
        m[2].1 = Value::String("<f2".into());
        m[3].1 = Value::Array(vec![Value::from(1u64)]);
        assert!(numbers(&Value::Map(m), "a").unwrap_err().0.contains("finite"));
    }

    #[test]
    fn malformed_arrays_are_errors_in_words() {
        let bad = |v: Value| numbers(&v, "observation.state").unwrap_err().0;
        let base = |data: Vec<u8>, dtype: &str, shape: Vec<u64>| {
            Value::Map(vec![
                (Value::Binary(b"__ndarray__".to_vec()), Value::Boolean(true)),
                (Value::Binary(b"data".to_vec()), Value::Binary(data)),
                (Value::Binary(b"dtype".to_vec()), Value::String(dtype.into())),
                (Value::Binary(b"shape".to_vec()), Value::Array(shape.into_iter().map(Value::from).collect())),
            ])
        };
        assert!(bad(base(vec![0; 12], "<f4", vec![2])).contains("12 data bytes"));
        assert!(bad(base(vec![0; 8], "<c8", vec![1])).contains("not supported"));
        assert!(bad(base(vec![0; 8], "|O", vec![1])).contains("not supported"));
        assert!(bad(base(vec![], "<f4", vec![1 << 40, 1 << 40])).contains("more than"));
        assert!(bad(base(f64::NAN.to_le_bytes().to_vec(), "<f8", vec![1])).contains("finite"));
        assert!(bad(Value::String("1.0".into())).contains("numbers"));
        // (rmpv reads the reserved byte 0xc1 as nil, which no request field accepts.)
        assert!(entries(&decode(&[0xc1]).unwrap(), "a request").is_err());
        assert!(decode(&[0x92, 0x01]).is_err(), "truncated");
        assert!(decode(&[0x01, 0x02]).unwrap_err().0.contains("after"));
        // Nesting past the limit.
        assert!(decode(&[0x91; 64]).is_err());
        assert!(decode(&[0x91, 0x91, 0x91, 0x01]).is_ok());
    }
}
