"""Drives `tacstyle serve` with openpi-client from PyPI: reads the metadata, sends one recorded
episode (float32 arrays, a reset and a z with the first observation, a camera image the policy
does not read with the second), prints the actions, what the server ignored and the error a
malformed observation raises, as JSON. Arguments: PORT EPISODE_JSON Z."""

import json
import sys

import numpy as np
from openpi_client import websocket_client_policy

port, path, z = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
client = websocket_client_policy.WebsocketClientPolicy(host="127.0.0.1", port=port)
metadata = client.get_server_metadata()
actions = []
dtype = shape = None
ignored = None
for i, row in enumerate(json.load(open(path))):
    obs = {
        "observation.state": np.asarray(row["state"], dtype=np.float32),
        "observation.tactile": np.asarray(row["tactile"], dtype=np.float32),
    }
    if i == 0:
        obs["reset"] = True
        obs["z"] = np.float64(z)
    if i == 1:
        # A camera image, as clients written for openpi's image policies send: ignored, named.
        obs["observation/image"] = np.zeros((16, 16, 3), np.uint8)
    out = client.infer(obs)
    if i == 1:
        ignored = [str(k) for k in out.get("ignored", [])]
    dtype, shape = str(out["actions"].dtype), list(out["actions"].shape)
    actions.append([float(x) for x in out["actions"][0]])
try:
    client.infer({"observation.state": np.zeros(6, np.float32), "observation.tactile": np.zeros(3, np.float32)})
    error = None
except RuntimeError as e:
    error = str(e)
print(
    json.dumps(
        {"metadata": metadata, "actions": actions, "dtype": dtype, "shape": shape, "error": error, "ignored": ignored}
    )
)
