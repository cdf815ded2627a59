//! Compile-time layout checks and the layout hash of the messages.
//!
//! iceoryx2 matches a payload only by type name, size and alignment
//! (`docs/iceoryx2-notes.md`): two builds whose structs have the same size but
//! different fields would exchange garbage. Each message therefore states its
//! layout once, in the crate-private macro `message_layout!`, which
//!
//! * asserts at compile time the size, the alignment and every field's offset
//!   (`core::mem::offset_of!`);
//! * asserts that the fields tile the struct — each starts where the previous one
//!   ends and the last ends at the size — so there is no implicit padding;
//! * asserts that the fields are sorted by decreasing alignment (uORB rule);
//! * asserts that each listed type is the field's real type;
//! * builds a description string `LAYOUT` (field names, type codes, offsets) and its
//!   64-bit FNV-1a hash `LAYOUT_HASH`, which a daemon can publish as a service
//!   attribute and compare when opening a service.
//!
//! The type codes in the description (`"f64[3]"`) are written by hand so that the
//! hash does not depend on how a compiler version pretty-prints types; a test
//! checks them against the real types through [`TypeCode`].

/// FNV-1a 64-bit offset basis (Fowler–Noll–Vo, IETF draft-eastlake-fnv).
pub const FNV_OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a 64-bit prime.
pub const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// Continue an FNV-1a 64-bit hash `h` over `bytes` (`h = (h ^ b) · prime` per byte).
#[must_use]
pub const fn fnv1a_64_continue(mut h: u64, bytes: &[u8]) -> u64 {
    let mut i = 0;
    while i < bytes.len() {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(FNV_PRIME);
        i += 1;
    }
    h
}

/// FNV-1a 64-bit hash of `bytes`.
#[must_use]
pub const fn fnv1a_64(bytes: &[u8]) -> u64 {
    fnv1a_64_continue(FNV_OFFSET_BASIS, bytes)
}

/// The hand-written type code of a field type, as it appears in a `LAYOUT` string.
/// Only used by tests to check the codes written in `message_layout!`.
pub trait TypeCode {
    /// `"f64"`, `"u8[32]"`, `"Header"`, ...
    fn type_code() -> String;
}

macro_rules! impl_type_code {
    ($($t:ty => $code:literal),+ $(,)?) => {
        $(impl TypeCode for $t {
            fn type_code() -> String {
                $code.to_string()
            }
        })+
    };
}

impl_type_code!(f64 => "f64", i64 => "i64", u64 => "u64", u32 => "u32", u8 => "u8");

impl<T: TypeCode, const N: usize> TypeCode for [T; N] {
    fn type_code() -> String {
        format!("{}[{N}]", T::type_code())
    }
}

/// One field of a `LAYOUT` description, for tests and tools.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldLayout {
    /// Field name.
    pub name: &'static str,
    /// Hand-written type code (see [`TypeCode`]).
    pub code: &'static str,
    /// Byte offset from the start of the struct.
    pub offset: usize,
    /// Size in bytes.
    pub size: usize,
}

/// State the layout of a `#[repr(C)]` message and check it at compile time.
///
/// ```text
/// message_layout!(Header, size = 32, align = 8, chain = none, {
///     publish_time_ns: i64 = "i64" @ 0,
///     ...
/// });
/// ```
///
/// `chain = Header` prefixes the hash with `Header::LAYOUT`, so a change of the
/// common header changes every message's hash; `chain = [Header, GnssFix]` does the
/// same for every message nested in a field.
macro_rules! message_layout {
    (@chain none) => { $crate::messages::layout::FNV_OFFSET_BASIS };
    (@chain $nested:ident) => {
        $crate::messages::layout::fnv1a_64($nested::LAYOUT.as_bytes())
    };
    // A message that nests other messages: their layouts all enter the hash.
    (@chain [$($nested:ident),+]) => {{
        let mut h = $crate::messages::layout::FNV_OFFSET_BASIS;
        $(h = $crate::messages::layout::fnv1a_64_continue(h, $nested::LAYOUT.as_bytes());)+
        h
    }};
    ($ty:ident, size = $size:literal, align = $align:literal, chain = $chain:tt, {
        $($field:ident : $fty:ty = $code:literal @ $off:literal),+ $(,)?
    }) => {
        const _: () = {
            use core::mem::{align_of, offset_of, size_of};
            assert!(size_of::<$ty>() == $size, "size");
            assert!(align_of::<$ty>() == $align, "alignment");
            $(assert!(offset_of!($ty, $field) == $off, stringify!($field));)+
            let offsets = [$($off),+];
            let sizes = [$(size_of::<$fty>()),+];
            let aligns = [$(align_of::<$fty>()),+];
            assert!(offsets[0] == 0, "first field at offset 0");
            let mut i = 1;
            while i < offsets.len() {
                assert!(offsets[i] == offsets[i - 1] + sizes[i - 1], "implicit padding");
                assert!(aligns[i] <= aligns[i - 1], "fields not sorted by alignment");
                i += 1;
            }
            let last = offsets.len() - 1;
            assert!(offsets[last] + sizes[last] == $size, "trailing padding");
        };
        // Each listed type is the field's real type (a fn-pointer coercion that
        // fails to compile otherwise).
        $(const _: for<'a> fn(&'a $ty) -> &'a $fty = |m| &m.$field;)+

        impl $ty {
            /// Layout description: struct name, then `field:type@offset;` for each
            /// field in memory order, then the size.
            pub const LAYOUT: &'static str = concat!(
                stringify!($ty), "{",
                $(stringify!($field), ":", $code, "@", $off, ";",)+
                "}", $size
            );
            /// 64-bit FNV-1a hash of [`Self::LAYOUT`] (prefixed by the header's layout
            /// for messages): equal hashes mean equal layouts.
            pub const LAYOUT_HASH: u64 = $crate::messages::layout::fnv1a_64_continue(
                message_layout!(@chain $chain),
                Self::LAYOUT.as_bytes(),
            );
            /// The fields in memory order, as listed in [`Self::LAYOUT`].
            pub const FIELDS: &'static [$crate::messages::layout::FieldLayout] = &[$(
                $crate::messages::layout::FieldLayout {
                    name: stringify!($field),
                    code: $code,
                    offset: $off,
                    size: core::mem::size_of::<$fty>(),
                },
            )+];

            /// `(field, type code written in the layout, type code of the real type)`,
            /// for the test that the hand-written codes are right.
            #[cfg(test)]
            pub(crate) fn type_codes() -> Vec<(&'static str, &'static str, String)> {
                use $crate::messages::layout::TypeCode;
                vec![$((stringify!($field), $code, <$fty as TypeCode>::type_code()),)+]
            }
        }
    };
}

pub(crate) use message_layout;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_published_test_vectors() {
        // Test vectors from the FNV reference (draft-eastlake-fnv, appendix C).
        assert_eq!(fnv1a_64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a_64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a_64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn continuing_a_hash_equals_hashing_the_concatenation() {
        assert_eq!(fnv1a_64_continue(fnv1a_64(b"foo"), b"bar"), fnv1a_64(b"foobar"));
    }

    #[test]
    fn array_type_codes() {
        assert_eq!(<[f64; 3]>::type_code(), "f64[3]");
        assert_eq!(<[u8; 64]>::type_code(), "u8[64]");
    }
}
