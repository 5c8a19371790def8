"""Write checker.png (docs/images/textured): a 64x64 sRGB checker of 8x8
squares in four colours with a white grid line, written with zlib alone."""
import struct
import zlib

SIZE, SQUARE = 64, 8
COLOURS = [(230, 80, 40), (250, 210, 60), (40, 120, 200), (60, 170, 90)]


def texel(x, y):
    if x % SQUARE == 0 or y % SQUARE == 0:
        return (245, 245, 240)
    i, j = x // SQUARE, y // SQUARE
    return COLOURS[(i + j) % 2 + 2 * ((i // 4 + j // 4) % 2)]


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


rows = b"".join(b"\0" + bytes(c for x in range(SIZE) for c in texel(x, y)) for y in range(SIZE))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", SIZE, SIZE, 8, 2, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")
with open(__file__.rsplit("/", 1)[0] + "/checker.png", "wb") as f:
    f.write(png)
