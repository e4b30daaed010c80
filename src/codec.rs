//! The checkpoint's byte format: little-endian fields (f64 as its bits, so every value comes
//! back bit for bit) framed by a magic header, a format version, the payload length and a
//! checksum, so that a truncated or corrupted file is refused instead of misread. The same
//! encoding, one way only ([`Encode`]), is what the scene fingerprint hashes: it changes with
//! a value, never with a Rust name or a dependency's `Debug` output.

use glam::DVec3;

/// The first bytes of every checkpoint.
pub const MAGIC: &[u8; 8] = b"PDEMCKPT";

/// Bumped whenever the payload layout or the scene fingerprint changes: an older file is
/// refused, never misread.
pub const VERSION: u32 = 12;

/// Magic, version, payload length, checksum.
const HEADER_LEN: usize = 8 + 4 + 8 + 8;

/// Appends encoded fields to a byte buffer.
#[derive(Default)]
pub struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    pub fn put<T: Encode>(&mut self, v: &T) -> &mut Self {
        v.put(self);
        self
    }

    fn bytes(&mut self, b: &[u8]) {
        self.buf.extend_from_slice(b);
    }

    /// The payload framed by the header.
    pub fn seal(self) -> Vec<u8> {
        let mut out = Vec::with_capacity(HEADER_LEN + self.buf.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(self.buf.len() as u64).to_le_bytes());
        out.extend_from_slice(&crate::hash::fnv1a(&self.buf).to_le_bytes());
        out.extend_from_slice(&self.buf);
        out
    }

    /// The payload alone (for fingerprints).
    pub fn into_inner(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads encoded fields back; every read is bounds-checked.
pub struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    /// A reader over an unframed payload (a part of a checkpoint).
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes }
    }

    /// Checks the header of a sealed file and returns a reader over its payload; the error
    /// says what is wrong with the file in words.
    pub fn open(file: &'a [u8]) -> Result<Self, String> {
        if file.len() < MAGIC.len() || &file[..MAGIC.len()] != MAGIC {
            return Err("not a polydem checkpoint (its first bytes are not the checkpoint header)".into());
        }
        if file.len() < HEADER_LEN {
            return Err(format!("truncated: {} bytes, shorter than the {HEADER_LEN}-byte header", file.len()));
        }
        let word = |at: usize| u64::from_le_bytes(file[at..at + 8].try_into().expect("8 bytes"));
        let version = u32::from_le_bytes(file[8..12].try_into().expect("4 bytes"));
        if version != VERSION {
            return Err(format!(
                "written in checkpoint format version {version}, but this polydem reads version {VERSION}: \
                 continue the run with the polydem that wrote it, or start it again"
            ));
        }
        let (len, sum) = (word(12), word(20));
        let payload = &file[HEADER_LEN..];
        if payload.len() as u64 != len {
            let what = if (payload.len() as u64) < len { "truncated" } else { "corrupted" };
            return Err(format!(
                "{what}: the header announces {len} bytes of state but the file holds {} (a copy or a write that \
                 did not finish?)",
                payload.len()
            ));
        }
        if crate::hash::fnv1a(payload) != sum {
            return Err("corrupted: the checksum of its contents does not match the header".into());
        }
        Ok(Self::new(payload))
    }

    pub fn get<T: Codec>(&mut self) -> Result<T, String> {
        T::get(self)
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.bytes.len() < n {
            return Err("malformed: its contents end before the state does".into());
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }

    /// Fails unless every byte was read (the layout matched to the end).
    pub fn finish(self) -> Result<(), String> {
        if self.bytes.is_empty() {
            Ok(())
        } else {
            Err(format!("malformed: {} bytes left over after the state", self.bytes.len()))
        }
    }
}

/// A value with a fixed byte encoding: what a fingerprint hashes.
pub trait Encode {
    fn put(&self, w: &mut Writer);
}

/// A value that is also read back (a checkpoint's fields).
pub trait Codec: Encode + Sized {
    fn get(r: &mut Reader) -> Result<Self, String>;
}

macro_rules! codec_number {
    ($($t:ty),*) => {$(
        impl Encode for $t {
            fn put(&self, w: &mut Writer) {
                w.bytes(&self.to_le_bytes());
            }
        }
        impl Codec for $t {
            fn get(r: &mut Reader) -> Result<Self, String> {
                let b = r.take(std::mem::size_of::<$t>())?;
                Ok(<$t>::from_le_bytes(b.try_into().expect("sized")))
            }
        }
    )*};
}

// f64::to_le_bytes is the bit pattern: NaN payloads and signed zeros survive
codec_number!(u8, u16, u32, u64, f64);

impl Encode for usize {
    fn put(&self, w: &mut Writer) {
        (*self as u64).put(w);
    }
}

impl Codec for usize {
    fn get(r: &mut Reader) -> Result<Self, String> {
        usize::try_from(u64::get(r)?).map_err(|_| "malformed: a count too large for this machine".to_string())
    }
}

impl Encode for bool {
    fn put(&self, w: &mut Writer) {
        (*self as u8).put(w);
    }
}

impl Codec for bool {
    fn get(r: &mut Reader) -> Result<Self, String> {
        match u8::get(r)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("malformed: {b} where a true/false byte belongs")),
        }
    }
}

impl Encode for DVec3 {
    fn put(&self, w: &mut Writer) {
        w.put(&self.x).put(&self.y).put(&self.z);
    }
}

impl Codec for DVec3 {
    fn get(r: &mut Reader) -> Result<Self, String> {
        Ok(DVec3::new(r.get()?, r.get()?, r.get()?))
    }
}

impl Encode for String {
    fn put(&self, w: &mut Writer) {
        self.len().put(w);
        w.bytes(self.as_bytes());
    }
}

impl Codec for String {
    fn get(r: &mut Reader) -> Result<Self, String> {
        let n = r.get()?;
        String::from_utf8(r.take(n)?.to_vec()).map_err(|_| "malformed: a name that is not UTF-8".to_string())
    }
}

impl<T: Encode> Encode for Vec<T> {
    fn put(&self, w: &mut Writer) {
        self.len().put(w);
        for v in self {
            v.put(w);
        }
    }
}

impl<T: Codec> Codec for Vec<T> {
    fn get(r: &mut Reader) -> Result<Self, String> {
        let n: usize = r.get()?;
        // every element takes at least a byte: a corrupt count cannot allocate past the file
        let mut v = Vec::with_capacity(n.min(r.bytes.len()));
        for _ in 0..n {
            v.push(r.get()?);
        }
        Ok(v)
    }
}

impl<T: Encode> Encode for Option<T> {
    fn put(&self, w: &mut Writer) {
        self.is_some().put(w);
        if let Some(v) = self {
            v.put(w);
        }
    }
}

impl<T: Codec> Codec for Option<T> {
    fn get(r: &mut Reader) -> Result<Self, String> {
        Ok(if r.get()? { Some(r.get()?) } else { None })
    }
}

impl<A: Encode, B: Encode> Encode for (A, B) {
    fn put(&self, w: &mut Writer) {
        w.put(&self.0).put(&self.1);
    }
}

impl<A: Codec, B: Codec> Codec for (A, B) {
    fn get(r: &mut Reader) -> Result<Self, String> {
        Ok((r.get()?, r.get()?))
    }
}

impl<A: Encode, B: Encode, C: Encode> Encode for (A, B, C) {
    fn put(&self, w: &mut Writer) {
        w.put(&self.0).put(&self.1).put(&self.2);
    }
}

impl<A: Codec, B: Codec, C: Codec> Codec for (A, B, C) {
    fn get(r: &mut Reader) -> Result<Self, String> {
        Ok((r.get()?, r.get()?, r.get()?))
    }
}

impl<T: Encode, const N: usize> Encode for [T; N] {
    fn put(&self, w: &mut Writer) {
        for v in self {
            v.put(w);
        }
    }
}

impl<T: Codec + Copy + Default, const N: usize> Codec for [T; N] {
    fn get(r: &mut Reader) -> Result<Self, String> {
        let mut a = [T::default(); N];
        for v in &mut a {
            *v = r.get()?;
        }
        Ok(a)
    }
}

/// `Encode` for a struct as the listed fields in order: `encode_struct!(Type { a, b, c });`.
macro_rules! encode_struct {
    ($t:ty { $($f:ident),* $(,)? }) => {
        impl $crate::codec::Encode for $t {
            fn put(&self, w: &mut $crate::codec::Writer) {
                $( w.put(&self.$f); )*
            }
        }
    };
}
pub(crate) use encode_struct;

/// `Codec` for a struct as all its fields in order: `codec_struct!(Type { a, b, c });`.
macro_rules! codec_struct {
    ($t:ty { $($f:ident),* $(,)? }) => {
        $crate::codec::encode_struct!($t { $($f),* });
        impl $crate::codec::Codec for $t {
            fn get(r: &mut $crate::codec::Reader) -> Result<Self, String> {
                Ok(Self { $( $f: r.get()? ),* })
            }
        }
    };
}
pub(crate) use codec_struct;

/// The name a scene gives an option: its serde name, one definition for reading scenes,
/// writing tables and encoding (a new variant touches only its own enum).
pub fn option_name<T: serde::Serialize>(v: &T) -> String {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        other => unreachable!("an option serializes to its name, not {other:?}"),
    }
}

/// `Encode` for option enums as their [`option_name`]: stable under reordering or renaming the
/// Rust variants, and nothing to add when a variant is added.
macro_rules! encode_by_name {
    ($($t:ty),* $(,)?) => {
        $(impl $crate::codec::Encode for $t {
            fn put(&self, w: &mut $crate::codec::Writer) {
                w.put(&$crate::codec::option_name(self));
            }
        })*
    };
}
pub(crate) use encode_by_name;

#[cfg(test)]
mod tests {
    use super::*;

    fn sealed() -> Vec<u8> {
        let mut w = Writer::default();
        w.put(&-0.0f64).put(&f64::MIN_POSITIVE).put(&vec![Some(DVec3::new(1.0, 2.0, 3.0)), None]);
        w.put(&"drum".to_string()).put(&[7u64, 8]);
        w.seal()
    }

    #[test]
    fn round_trip_is_bit_exact() {
        let file = sealed();
        let mut r = Reader::open(&file).unwrap();
        assert_eq!(r.get::<f64>().unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(r.get::<f64>().unwrap(), f64::MIN_POSITIVE);
        assert_eq!(r.get::<Vec<Option<DVec3>>>().unwrap(), vec![Some(DVec3::new(1.0, 2.0, 3.0)), None]);
        assert_eq!(r.get::<String>().unwrap(), "drum");
        assert_eq!(r.get::<[u64; 2]>().unwrap(), [7, 8]);
        r.finish().unwrap();
    }

    #[test]
    fn every_truncation_and_any_flipped_bit_is_refused() {
        let file = sealed();
        for n in 0..file.len() {
            assert!(Reader::open(&file[..n]).is_err(), "{n} bytes accepted");
        }
        for k in 0..file.len() {
            let mut bad = file.clone();
            bad[k] ^= 0x10;
            assert!(Reader::open(&bad).is_err(), "a flipped bit in byte {k} accepted");
        }
    }

    #[test]
    fn errors_say_what_is_wrong() {
        let file = sealed();
        assert!(Reader::open(b"# vtk DataFile").err().unwrap().contains("not a polydem checkpoint"));
        assert!(Reader::open(&file[..file.len() - 3]).err().unwrap().starts_with("truncated"));
        let mut newer = file.clone();
        newer[8] = (VERSION + 1) as u8;
        assert!(Reader::open(&newer).err().unwrap().contains(&format!("version {}", VERSION + 1)));
    }
}
