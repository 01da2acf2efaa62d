"""Stand-in for the PyPI-only libusb_package module that cflib imports at load time.

Only cflib's USB drivers (Crazyradio, USB cable) call it; the recordings use the UDP driver, so
finding no libusb backend here is the right answer."""


def find_library(*args, **kwargs):
    return None


def get_libusb1_backend(*args, **kwargs):
    return None
