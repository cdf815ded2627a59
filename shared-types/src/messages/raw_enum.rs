//! Enumerations carried as raw integers.
//!
//! A `#[repr(u8)]` Rust enum read from shared memory is undefined behaviour when
//! the byte holds no valid discriminant (a newer or corrupt writer). Messages
//! therefore store the raw `u8`; the accessor converts with `TryFrom<u8>` and
//! reports an unknown value as [`InvalidEnum`].

/// A raw enumeration byte in a message holds no known variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("invalid value {value} in field `{field}` of {message}")]
pub struct InvalidEnum {
    /// Message type (`"GnssFix"`).
    pub message: &'static str,
    /// Field name (`"fix_quality"`).
    pub field: &'static str,
    /// The raw value read.
    pub value: u8,
}

/// Define a `#[repr(u8)]` enum with `TryFrom<u8>` and `as_raw()`; the message
/// accessor maps the `TryFrom` error to an [`InvalidEnum`] naming the field.
macro_rules! raw_enum {
    (
        $(#[$meta:meta])*
        pub enum $name:ident {
            $($(#[$vmeta:meta])* $variant:ident = $value:literal),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr(u8)]
        pub enum $name {
            $($(#[$vmeta])* $variant = $value),+
        }

        impl $name {
            /// All variants, in discriminant order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The raw byte stored in messages.
            #[must_use]
            pub const fn as_raw(self) -> u8 {
                self as u8
            }
        }

        impl TryFrom<u8> for $name {
            /// The unknown raw value.
            type Error = u8;

            fn try_from(raw: u8) -> Result<Self, u8> {
                match raw {
                    $($value => Ok($name::$variant),)+
                    other => Err(other),
                }
            }
        }
    };
}

pub(crate) use raw_enum;

/// Decode `raw` as `E`, naming the message and field on failure.
pub(crate) fn decode<E: TryFrom<u8, Error = u8>>(
    raw: u8,
    message: &'static str,
    field: &'static str,
) -> Result<E, InvalidEnum> {
    E::try_from(raw).map_err(|value| InvalidEnum { message, field, value })
}
