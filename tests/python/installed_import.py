"""Install.PythonModuleFromThePrefix: the installed package imports from PREFIX/lib/python3/dist-packages (not from
the build tree) and predicts with the installed cards. Usage: python installed_import.py PREFIX."""
import os
import sys

prefix = os.path.realpath(sys.argv[1])
site = os.path.join(prefix, "lib", "python3", "dist-packages")
sys.path.insert(0, site)  # CTest empties PYTHONPATH: the build tree's package is not on the path
import auger  # noqa: E402

where = os.path.realpath(auger.__file__)
assert where.startswith(site + os.sep), "auger imported from %s, not from %s" % (where, site)
flow = auger.reduced.predict(os.path.join(prefix, "share", "auger", "models", "reduced", "wheat_flour_default.toml"),
                             100)["mass_flow_kg_s"][0]
assert 0.7 < flow < 0.9, flow
print("auger from", os.path.dirname(where), "predicts", flow, "kg/s at 100 r/min")
