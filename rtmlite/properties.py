"""OpenRTM-aist's Properties: a tree of string values addressed by dotted keys.

The same semantics as ``OpenRTM_aist.Properties`` for the subset components and
rtc.conf use: values and defaults per node, ``getNode`` creating sub-trees,
Java-properties style files (``key: value`` / ``key = value``, ``#``/``!``
comments, ``\\`` continuation lines).
"""


def yes_no(text, default=None):
    """An OpenRTM switch (``YES``/``NO``, any case, surrounding blanks ignored) as a bool;
    any other text, including an absent (empty) key, gives ``default``.

    OpenRTM's rule (``coil.toBool(text, "YES", "NO", default)``) for every rtc.conf and
    port switch. Callers that must not guess pass no default and report None (the
    manager's keys, checked at start). ``true``/``on``/``1`` are not YES here, as in
    OpenRTM; only configuration variables of type bool take those (rtmlite.config).
    """
    word = str(text).strip().upper()
    if word == "YES":
        return True
    if word == "NO":
        return False
    return default


class Properties:
    """A node: name, value, default value and ordered children."""

    def __init__(self, key="", value="", defaults_str=None, prop=None):
        self.name = key
        self.value = value
        self.default_value = ""
        self.leaf = []
        self.root = None
        if defaults_str is not None:
            self.setDefaults(defaults_str)
        if prop is not None:
            self.mergeProperties(prop)

    # ---- node access -------------------------------------------------------
    def _child(self, name, create):
        for child in self.leaf:
            if child.name == name:
                return child
        if not create:
            return None
        child = Properties(name)
        child.root = self
        self.leaf.append(child)
        return child

    def _walk(self, key, create):
        node = self
        for part in _split_key(key):
            node = node._child(part, create)
            if node is None:
                return None
        return node

    def findNode(self, key):
        """The node at key, or None."""
        return self._walk(key, False)

    def getNode(self, key):
        """The node at key, created (empty) when missing."""
        return self._walk(key, True)

    def hasKey(self, key):
        return self.findNode(key) is not None

    # ---- values --------------------------------------------------------------
    def getProperty(self, key, default=None):
        """Value at key; else its default; else ``default`` (or "" when not given)."""
        node = self.findNode(key)
        if node is not None:
            if node.value:
                return node.value
            if node.default_value:
                return node.default_value
        return "" if default is None else default

    def getDefault(self, key):
        node = self.findNode(key)
        return node.default_value if node is not None else ""

    def setProperty(self, key, value):
        """Set key's value; return the previous value."""
        node = self.getNode(key)
        previous = node.value
        node.value = str(value)
        return previous

    def setDefault(self, key, value):
        node = self.getNode(key)
        node.default_value = str(value)
        return node.default_value

    def setDefaults(self, defaults_str):
        """Defaults from OpenRTM's flat list ``[k1, v1, k2, v2, ..., ""]``."""
        items = list(defaults_str)
        for i in range(0, len(items) - 1, 2):
            key = str(items[i]).strip()
            if key:
                self.setDefault(key, str(items[i + 1]).strip())

    def removeNode(self, name):
        for i, child in enumerate(self.leaf):
            if child.name == name:
                return self.leaf.pop(i)
        return None

    def getName(self):
        return self.name

    def getValue(self):
        return self.value

    def getDefaultValue(self):
        return self.default_value

    def getLeaf(self):
        return self.leaf

    def propertyNames(self):
        """All full keys below this node that carry a value or a default."""
        return [key for key, _ in self.items()]

    def items(self):
        """(full key, effective value) pairs below this node, in insertion order."""
        result = []
        for child in self.leaf:
            child._collect(child.name, result)
        return result

    def _collect(self, prefix, out):
        if self.value or self.default_value:
            out.append((prefix, self.value or self.default_value))
        for child in self.leaf:
            child._collect(prefix + "." + child.name, out)

    def size(self):
        return len(self.items())

    def mergeProperties(self, other):
        """Copy every value of other (including its defaults as values) over self."""
        for key, value in other.items():
            self.setProperty(key, value)
        return self

    # ---- files ---------------------------------------------------------------
    def load(self, stream):
        """Read Java-properties style lines from a file object or a list of lines."""
        pending = ""
        for raw in stream:
            line = raw.strip()
            if not pending and (not line or line[0] in "#!"):
                continue
            if line.endswith("\\") and not line.endswith("\\\\"):
                pending += line[:-1]
                continue
            line, pending = pending + line, ""
            key, value = _split_key_value(line)
            if key:
                self.setProperty(key, value)

    def __str__(self):
        return "\n".join("%s: %s" % kv for kv in self.items())


def _split_key(key):
    return [part.strip() for part in str(key).split(".")] if key else []


def _split_key_value(line):
    """Split at the first unescaped ':' or '=' (OpenRTM splitKeyValue)."""
    for i, char in enumerate(line):
        if char in ":=" and (i == 0 or line[i - 1] != "\\"):
            return line[:i].strip(), line[i + 1:].strip()
    return line.strip(), ""
