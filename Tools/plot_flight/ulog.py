"""Minimal ULog reader (docs.px4.io "ULog File Format", version 1) for the plot tools.

Reads formats, info, parameters, logged text, dropouts and every subscription's data into
numpy arrays with flattened field names ("xyz[0]", "inner.a", padding dropped), like pyulog.
Tolerates a truncated tail (parsing stops at the last complete message). Needs only numpy.
"""

import struct

import numpy as np

MAGIC = b"ULog\x01\x12\x35"
_PRIMITIVES = {
    "int8_t": "i1", "uint8_t": "u1", "int16_t": "<i2", "uint16_t": "<u2", "int32_t": "<i4",
    "uint32_t": "<u4", "int64_t": "<i8", "uint64_t": "<u8", "float": "<f4", "double": "<f8",
    "bool": "u1", "char": "u1",
}


class ULogError(Exception):
    pass


def _parse_fields(text):
    fields = []
    for item in text.split(";"):
        if not item:
            continue
        ftype, name = item.split(" ", 1)
        count = 0
        if "[" in ftype:
            ftype, n = ftype[:-1].split("[")
            count = int(n)
        fields.append((ftype, count, name))
    return fields


class Dataset:
    """One subscription (topic instance): data[name] -> numpy array, one value per sample."""

    def __init__(self, name, multi_id, data):
        self.name = name
        self.multi_id = multi_id
        self.data = data

    def __len__(self):
        return len(self.data.get("timestamp", []))

    def has(self, field):
        return field in self.data

    def array(self, prefix):
        """Columns prefix[0], prefix[1], ... as a (samples, n) array (empty if none)."""
        cols = []
        i = 0
        while f"{prefix}[{i}]" in self.data:
            cols.append(self.data[f"{prefix}[{i}]"])
            i += 1
        return np.column_stack(cols) if cols else np.zeros((len(self), 0))


class ULog:
    def __init__(self, path):
        with open(path, "rb") as f:
            raw = f.read()
        if len(raw) < 16 or raw[:7] != MAGIC:
            raise ULogError(f"{path}: not a ULog file")
        self.version = raw[7]
        self.start_timestamp = struct.unpack_from("<Q", raw, 8)[0]
        self.formats = {}
        self.info = {}
        self.params = {}
        self.logged = []      # (timestamp, level, text)
        self.dropouts = []    # duration ms
        self.truncated = False
        subs = {}             # msg_id -> (name, multi_id, [payload bytes])
        pos = 16
        n = len(raw)
        while pos < n:
            if n - pos < 3:
                self.truncated = True
                break
            size, mtype = struct.unpack_from("<HB", raw, pos)
            if n - pos - 3 < size:
                self.truncated = True
                break
            p = raw[pos + 3:pos + 3 + size]
            pos += 3 + size
            t = chr(mtype)
            if t == "F":
                name, fields = p.decode("utf-8", "replace").split(":", 1)
                self.formats[name] = _parse_fields(fields)
            elif t in "IP":
                klen = p[0]
                key = p[1:1 + klen].decode("utf-8", "replace")
                target = self.info if t == "I" else self.params
                target[key.split(" ", 1)[1]] = self._value(key.split(" ", 1)[0], p[1 + klen:])
            elif t == "A":
                multi_id, msg_id = struct.unpack_from("<BH", p, 0)
                subs[msg_id] = (p[3:].decode("utf-8", "replace"), multi_id, [])
            elif t == "D":
                msg_id = struct.unpack_from("<H", p, 0)[0]
                if msg_id in subs:
                    subs[msg_id][2].append(p[2:])
            elif t == "L":
                level = p[0]
                ts = struct.unpack_from("<Q", p, 1)[0]
                self.logged.append((ts, chr(level), p[9:].decode("utf-8", "replace")))
            elif t == "O":
                self.dropouts.append(struct.unpack_from("<H", p, 0)[0])
        self.datasets = []
        for _, (name, multi_id, payloads) in sorted(subs.items()):
            self.datasets.append(Dataset(name, multi_id, self._decode(name, payloads)))

    @staticmethod
    def _value(ftype, raw):
        if ftype.startswith("char["):
            return raw.decode("utf-8", "replace")
        code = {"int32_t": "<i", "float": "<f", "uint32_t": "<I", "int64_t": "<q", "uint64_t": "<Q",
                "double": "<d", "uint8_t": "<B", "int8_t": "<b"}.get(ftype)
        return struct.unpack_from(code, raw)[0] if code and len(raw) >= struct.calcsize(code) else raw

    def _dtype(self, name, depth=0):
        if depth > 16:
            raise ULogError("nested formats too deep")
        names, formats = [], []
        for ftype, count, fname in self.formats[name]:
            base = _PRIMITIVES.get(ftype)
            sub = np.dtype(base) if base else self._dtype(ftype, depth + 1)
            names.append(fname)
            formats.append((sub, (count,)) if count else sub)
        return np.dtype({"names": names, "formats": formats})

    def _decode(self, name, payloads):
        if name not in self.formats:
            return {}
        dtype = self._dtype(name)
        # Trailing padding is not logged: pad every sample to the full struct size.
        buf = b"".join(p[:dtype.itemsize].ljust(dtype.itemsize, b"\0") for p in payloads)
        rec = np.frombuffer(buf, dtype=dtype)
        out = {}
        self._flatten(rec, name, "", out)
        return out

    def _flatten(self, rec, fmt, prefix, out):
        for ftype, count, fname in self.formats[fmt]:
            if fname.startswith("_padding"):
                continue
            col = rec[fname]
            for i in range(count or 1):
                key = prefix + fname + (f"[{i}]" if count else "")
                v = col[:, i] if count else col
                if ftype in _PRIMITIVES:
                    out[key] = np.asarray(v)
                else:
                    self._flatten(v, ftype, key + ".", out)

    def dataset(self, name, multi_id=0):
        for d in self.datasets:
            if d.name == name and d.multi_id == multi_id:
                return d
        return None
