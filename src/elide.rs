//! Settings left out of serialized configs at their defaults.
//!
//! An artifact id is the hash of the serialized config that made it, so a setting added later
//! serializes only when it is set: every id hashed before it existed stays as it was. The
//! predicates here are the `skip_serializing_if` of those settings. `hrc config show` prints
//! every setting anyway, inside [`showing_all`]; nothing that hashes a config runs there.

use std::cell::Cell;

thread_local! {
    static ALL: Cell<bool> = const { Cell::new(false) };
}

/// Whether a setting that is at its default (`at_default`) is left out: always, except inside
/// [`showing_all`].
pub fn skip(at_default: bool) -> bool {
    at_default && !ALL.get()
}

/// `skip_serializing_if` for a setting whose default is `T::default()`.
pub fn default<T: Default + PartialEq>(x: &T) -> bool {
    skip(*x == T::default())
}

/// `skip_serializing_if` for a count whose default is 1.
pub fn one<T: From<u8> + PartialEq>(x: &T) -> bool {
    skip(*x == T::from(1))
}

/// Runs `f` with every setting serialized, defaults included (on this thread).
pub fn showing_all<T>(f: impl FnOnce() -> T) -> T {
    /// Restores the flag however `f` ends.
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            ALL.set(self.0);
        }
    }
    let _restore = Restore(ALL.replace(true));
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize)]
    struct Setting {
        kept: u32,
        #[serde(skip_serializing_if = "default")]
        flag: bool,
        #[serde(skip_serializing_if = "one")]
        count: usize,
    }

    #[test]
    fn defaults_are_left_out_except_when_showing_all() {
        let s = Setting {
            kept: 3,
            flag: false,
            count: 1,
        };
        let text = |s: &Setting| serde_json::to_string(s).unwrap();
        assert_eq!(text(&s), r#"{"kept":3}"#);
        assert_eq!(
            showing_all(|| text(&s)),
            r#"{"kept":3,"flag":false,"count":1}"#
        );
        // The flag is restored afterwards, and set values always serialize.
        assert_eq!(text(&s), r#"{"kept":3}"#);
        let set = Setting {
            kept: 3,
            flag: true,
            count: 4,
        };
        assert_eq!(text(&set), r#"{"kept":3,"flag":true,"count":4}"#);
    }
}
