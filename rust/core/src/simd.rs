//! Run-time dispatch to the AVX2 + FMA builds of the hot loops (the default x86-64 target has
//! SSE2 only).
//!
//! Two kinds of code use it:
//! * loops compiled twice, for the baseline target and with `#[target_feature(enable =
//!   "avx2,fma")]`: the Newmark step, the tangent propagation, the MR film quadrature, the finite
//!   film's banded and separable solvers. Both builds run the same operations in the same order
//!   (Rust never contracts `a * b + c` into a fused multiply-add, and `mul_add` is exact in both),
//!   so they give the same bits; [`avx2_fma`] picks the build, and the tests run each loop on
//!   both builds with [`portable`] and compare them bit for bit.
//! * the matrix-vector kernel written with AVX2 intrinsics (the integrator's `kernels`): its
//!   fused multiply-adds round differently from the portable loop, so it dispatches on
//!   [`has_avx2_fma`] alone (not switched by [`portable`]) and is tested against the portable
//!   loop to a rounding bound and against a scalar `mul_add` loop bit for bit.

#[cfg(test)]
use std::cell::Cell;

#[cfg(test)]
thread_local! {
    /// Tests: run the baseline builds on this thread.
    static PORTABLE: Cell<bool> = const { Cell::new(false) };
}

/// Whether the CPU has AVX2 and FMA (detected once by the standard library, then cached).
#[inline(always)]
pub(crate) fn has_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether to run the AVX2 + FMA build of a loop compiled twice: the CPU has the features (and,
/// in tests, [`portable`] is not in force on this thread).
#[inline(always)]
pub(crate) fn avx2_fma() -> bool {
    #[cfg(test)]
    if PORTABLE.with(Cell::get) {
        return false;
    }
    has_avx2_fma()
}

/// A method compiled twice: `fn name(&self or &mut self, args) -> R => body, fast;` defines
/// `name`, which runs `body` (an `#[inline(always)]` method of the same arguments) from `fast`,
/// the same body compiled for AVX2 + FMA, when [`avx2_fma`] says so, and from the baseline build
/// otherwise. Both builds run the same operations in the same order (see the module's text).
macro_rules! compiled_twice {
    (
        $(#[$attr:meta])*
        $vis:vis fn $name:ident(&mut $s:ident $(, $arg:ident: $ty:ty)* $(,)?) $(-> $ret:ty)?
        => $body:ident, $fast:ident;
    ) => {
        $crate::simd::compiled_twice! {
            @emit [&mut $s] $s $(#[$attr])* $vis fn $name($($arg: $ty),*) $(-> $ret)?
            => $body, $fast
        }
    };
    (
        $(#[$attr:meta])*
        $vis:vis fn $name:ident(&$s:ident $(, $arg:ident: $ty:ty)* $(,)?) $(-> $ret:ty)?
        => $body:ident, $fast:ident;
    ) => {
        $crate::simd::compiled_twice! {
            @emit [&$s] $s $(#[$attr])* $vis fn $name($($arg: $ty),*) $(-> $ret)?
            => $body, $fast
        }
    };
    (
        @emit [$($recv:tt)+] $s:ident $(#[$attr:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),*)
        $(-> $ret:ty)? => $body:ident, $fast:ident
    ) => {
        $(#[$attr])*
        $vis fn $name($($recv)+, $($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                if $crate::simd::avx2_fma() {
                    // SAFETY: the CPU supports the enabled features (checked above).
                    return unsafe { $s.$fast($($arg),*) };
                }
            }
            $s.$body($($arg),*)
        }

        #[doc = concat!("[`Self::", stringify!($body), "`] compiled for AVX2 + FMA (the same operations as the baseline build; see [`crate::simd`]).")]
        ///
        /// # Safety
        /// The CPU must support AVX2 and FMA ([`crate::simd::avx2_fma`]).
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        unsafe fn $fast($($recv)+, $($arg: $ty),*) $(-> $ret)? {
            $s.$body($($arg),*)
        }
    };
}
pub(crate) use compiled_twice;

/// Tests: `f` with the baseline builds of the loops compiled twice, on this thread.
#[cfg(test)]
pub(crate) fn portable<T>(f: impl FnOnce() -> T) -> T {
    struct Reset(bool);
    impl Drop for Reset {
        fn drop(&mut self) {
            PORTABLE.with(|p| p.set(self.0));
        }
    }
    let _reset = Reset(PORTABLE.with(|p| p.replace(true)));
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The switch the bit-for-bit tests rely on: `portable` turns the AVX2 builds off on this
    /// thread only, for its closure only (also when it panics), and leaves the detection alone.
    #[test]
    fn portable_turns_the_avx2_builds_off_on_this_thread_for_its_closure() {
        assert_eq!(avx2_fma(), has_avx2_fma());
        portable(|| {
            assert!(!avx2_fma());
            assert_eq!(std::thread::spawn(avx2_fma).join().unwrap(), has_avx2_fma());
            portable(|| assert!(!avx2_fma()));
            assert!(!avx2_fma());
        });
        assert_eq!(avx2_fma(), has_avx2_fma());
        let _ = std::panic::catch_unwind(|| portable(|| panic!("inside")));
        assert_eq!(avx2_fma(), has_avx2_fma());
    }
}
