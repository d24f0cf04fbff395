"""The Python module, checked with Debian's python3 (run by CTest as `python_module`).

Gymnasium's env checker is not installed (Debian does not package gymnasium): its checks are
written out here: seeding, spaces, return types, the meanings of terminated and truncated.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import ortamp
from ortamp import _core

SOURCE = os.environ.get("ORTAMP_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("ORTAMP_CLI", os.path.join(SOURCE, "build", "ortamp"))
KEPT_N05 = os.path.join(SOURCE, "bench", "instances", "n05.json")
ONE_BLOCKER = os.path.join(SOURCE, "tests", "data", "one_blocker_instance.json")


def random_action(rng, n):
    return {"object": int(rng.integers(n)),
            "continuous": rng.uniform(-1, 1, 4).astype(np.float32)}


def strip_timing(info):
    return {k: v for k, v in info.items() if k != "env_seconds"}


def assert_infos_equal(test, a, b):
    a, b = strip_timing(a), strip_timing(b)
    test.assertEqual(set(a), set(b))
    for k in a:
        if isinstance(a[k], np.ndarray):
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)
        else:
            test.assertEqual(a[k], b[k], k)


class Seeding(unittest.TestCase):
    def test_the_same_seed_gives_the_same_episode(self):
        env = ortamp.OrtampEnv(num_objects=5)
        obs1, info1 = env.reset(seed=11)
        obs2, info2 = env.reset(seed=11)
        np.testing.assert_array_equal(obs1, obs2)
        np.testing.assert_array_equal(info1["positions_m"], info2["positions_m"])
        obs3, _ = env.reset(seed=12)
        self.assertFalse(np.array_equal(obs1, obs3))

    def test_resets_without_a_seed_continue_the_sequence(self):
        a, b = ortamp.OrtampEnv(num_objects=5), ortamp.OrtampEnv(num_objects=5)
        a.reset(seed=5)
        obs, info = a.reset()
        self.assertEqual(info["episode_seed"], _core.next_seed(5))
        obs_b, _ = b.reset(seed=_core.next_seed(5))
        np.testing.assert_array_equal(obs, obs_b)

    def test_a_fresh_env_without_a_seed_draws_one(self):
        _, i1 = ortamp.OrtampEnv(num_objects=5).reset()
        _, i2 = ortamp.OrtampEnv(num_objects=5).reset()
        self.assertNotEqual(i1["episode_seed"], i2["episode_seed"])


class SpacesAndTypes(unittest.TestCase):
    def test_observations_lie_in_the_declared_space(self):
        for n in (2, 5, 10):
            env = ortamp.OrtampEnv(num_objects=n)
            self.assertEqual(env.observation_space.shape, (2 * n,))
            self.assertEqual(env.action_space["object"].n, n)
            rng = np.random.default_rng(n)
            for seed in range(5):
                obs, _ = env.reset(seed=seed)
                self.assertEqual(obs.dtype, np.float32)
                self.assertTrue(env.observation_space.contains(obs), obs)
                obs, *_ = env.step(random_action(rng, n))
                self.assertTrue(env.observation_space.contains(obs), obs)

    def test_sampled_actions_are_valid_and_step_returns_gymnasium_types(self):
        env = ortamp.OrtampEnv(num_objects=5)
        env.action_space.seed(3)
        env.reset(seed=1)
        action = env.action_space.sample()
        self.assertTrue(env.action_space.contains(action))
        result = env.step(action)
        self.assertEqual(len(result), 5)
        obs, reward, terminated, truncated, info = result
        self.assertIsInstance(obs, np.ndarray)
        self.assertIsInstance(reward, float)
        self.assertIs(type(terminated), bool)
        self.assertIs(type(truncated), bool)
        self.assertIsInstance(info, dict)
        for key in ("failure", "cause", "sub_actions", "object_id", "relocated", "env_seconds",
                    "ids", "positions_m", "base_x_m", "actions_taken", "max_actions"):
            self.assertIn(key, info)
        self.assertEqual(info["positions_m"].shape, (5, 2))
        self.assertEqual(sorted(info["ids"]), list(range(5)))
        self.assertEqual(len(info["sub_actions"]), 4)

    def test_terminated_means_the_target_grasped_and_truncated_the_action_limit(self):
        env = ortamp.OrtampEnv(num_objects=2)
        rng = np.random.default_rng(0)
        seen_terminated = seen_truncated = 0
        env.reset(seed=0, options={"instance": ONE_BLOCKER})
        for episode in range(30):
            done, relocated = False, 0
            while not done:
                a = random_action(rng, 2)
                if episode % 3 == 0:  # the scripted solution of this instance, now and then
                    a = ({"object": 1, "continuous": [0.7, 0.7, 0.5, 0.8]}
                         if relocated == 0 else {"object": 0, "continuous": [0.7, 0, 0, 0]})
                obs, reward, terminated, truncated, info = env.step(a)
                relocated = info["relocated"]
                self.assertFalse(terminated and truncated)
                if terminated:
                    seen_terminated += 1
                    self.assertEqual(a["object"], 0)
                    self.assertIsNone(info["failure"])
                    self.assertGreater(reward, 0)
                if truncated:
                    seen_truncated += 1
                    self.assertEqual(info["actions_taken"], info["max_actions"])
                if not (terminated or truncated):
                    self.assertLess(info["actions_taken"], info["max_actions"])
                done = terminated or truncated
            with self.assertRaisesRegex(ortamp.OrtampError, "the episode has ended"):
                env.step(random_action(rng, 2))
            env.reset(options={"instance": ONE_BLOCKER})
        self.assertGreater(seen_terminated, 0)
        self.assertGreater(seen_truncated, 0)


class DeterminismAgainstTheCli(unittest.TestCase):
    def play(self, args):
        out = subprocess.run([CLI, "play", *args], capture_output=True, text=True, check=True)
        return [json.loads(line) for line in out.stdout.splitlines() if line.strip()]

    def compare(self, cli_steps, env, actions):
        self.assertEqual(len(cli_steps), len(actions))
        for step, a in zip(cli_steps, actions):
            obs, reward, terminated, truncated, info = env.step(a)
            self.assertEqual(reward, step["reward"])
            self.assertEqual(terminated, step["terminated"])
            self.assertEqual(truncated, step["truncated"])
            self.assertEqual(info["failure"], step["failure"])
            self.assertEqual(info["object_id"], step["object_id"])
            self.assertEqual(list(info["sub_actions"]), step["sub_actions"])
            self.assertEqual(info["base_x_m"], step["base_x"])
            for (x, y), o in zip(info["positions_m"], step["objects"]):
                self.assertEqual((x, y), (o["x"], o["y"]))

    def test_a_random_episode_on_a_kept_instance_matches_ortamp_play(self):
        rng = np.random.default_rng(42)
        env = ortamp.OrtampEnv(num_objects=5)
        env.reset(seed=99, options={"instance": {"set": KEPT_N05, "index": 3}})
        actions = [random_action(rng, 5) for _ in range(5)]
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "actions.json")
            with open(path, "w") as f:
                json.dump([{"object": a["object"], "base_grasp": float(a["continuous"][0]),
                            "base_place": float(a["continuous"][1]),
                            "place": [float(a["continuous"][2]), float(a["continuous"][3])]}
                           for a in actions], f)
            steps = self.play(["--instance", KEPT_N05, "--index", "3", "--actions", path,
                               "--episode-seed", "99"])
        self.compare(steps, env, actions)

    def test_the_scripted_episode_matches_ortamp_play(self):
        path = os.path.join(SOURCE, "tests", "data", "one_blocker_actions.json")
        with open(path) as f:
            scripted = json.load(f)
        actions = [{"object": a["object"],
                    "continuous": [a.get("base_grasp", 0.0), a.get("base_place", 0.0),
                                   *a.get("place", [0.0, 0.0])]} for a in scripted]
        env = ortamp.OrtampEnv(num_objects=2)
        with open(ONE_BLOCKER) as f:
            instance = json.load(f)
        env.reset(seed=7, options={"instance": instance})
        steps = self.play(["--instance", ONE_BLOCKER, "--actions", path, "--episode-seed", "7"])
        self.assertTrue(steps[-1]["terminated"])
        self.compare(steps, env, actions)


class BadInput(unittest.TestCase):
    def setUp(self):
        self.env = ortamp.OrtampEnv(num_objects=5)
        self.env.reset(seed=0)

    def refused(self, action, pattern):
        with self.assertRaisesRegex(ortamp.OrtampError, pattern):
            self.env.step(action)
        # Refused before anything ran: the episode is where it was.
        _, _, _, _, info = self.env.step({"object": 1, "continuous": [1, 1, 0, 0]})
        self.assertEqual(info["actions_taken"], 1)
        self.env.reset(seed=0)

    def test_bad_actions_raise_the_cpp_message(self):
        self.assertTrue(issubclass(ortamp.OrtampError, ValueError))
        self.refused({"object": 9, "continuous": [0, 0, 0, 0]}, r"^action object 9 is out of range 0\.\.4$")
        self.refused({"object": -1, "continuous": [0, 0, 0, 0]}, "out of range")
        self.refused({"object": 1, "continuous": [0, 1.5, 0, 0]}, r"base_place = 1\.5.* outside \[-1, 1\]")
        self.refused({"object": 1, "continuous": [0, 0, math.nan, 0]}, "place_x is not finite")
        self.refused({"object": 1, "continuous": [0, 0, 0]}, "must hold 4 values")
        self.refused({"object": 1, "continuous": "abcd"}, "must be 4 numbers")
        self.refused({"object": 1.0, "continuous": [0, 0, 0, 0]}, "'object' must be an integer, got float")
        self.refused({"object": True, "continuous": [0, 0, 0, 0]}, "'object' must be an integer, got bool")
        self.refused({"object": 1}, "missing 'continuous'")
        self.refused({"object": 1, "continuous": [0] * 4, "base": 0}, "unknown key 'base'")
        self.refused((1, [0, 0, 0, 0]), "an action is a dict")
        self.env.step({"object": np.int64(1), "continuous": np.zeros(4, dtype=np.float32)})

    def test_bad_construction_reset_and_options_raise(self):
        with self.assertRaisesRegex(ortamp.OrtampError, "num_objects must be from 1 to 64, got 0"):
            ortamp.OrtampEnv(num_objects=0)
        with self.assertRaisesRegex(ortamp.OrtampError, "num_objects must be an integer"):
            ortamp.OrtampEnv(num_objects="5")
        with self.assertRaisesRegex(ortamp.OrtampError, "no_such_scene.json"):
            ortamp.OrtampEnv(num_objects=5, scene="/nonexistent/no_such_scene.json")
        with self.assertRaisesRegex(ortamp.OrtampError, "step before reset"):
            ortamp.OrtampEnv(num_objects=5).step({"object": 0, "continuous": [0] * 4})
        with self.assertRaisesRegex(ortamp.OrtampError, "seed must be from 0 to 2\\^64 - 1"):
            self.env.reset(seed=-1)
        with self.assertRaisesRegex(ortamp.OrtampError, "unknown reset option"):
            self.env.reset(seed=1, options={"instanse": 3})
        with self.assertRaisesRegex(ortamp.OrtampError, "index 50 is out of range 0..49"):
            self.env.reset(seed=1, options={"instance": {"set": KEPT_N05, "index": 50}})
        with self.assertRaisesRegex(ortamp.OrtampError, "the instance has 2 objects, the environment 5"):
            self.env.reset(seed=1, options={"instance": ONE_BLOCKER})
        with self.assertRaisesRegex(ortamp.OrtampError, "cannot read"):
            self.env.reset(seed=1, options={"instance": "/nonexistent.json"})


class Render(unittest.TestCase):
    def test_render_returns_an_rgb_frame_of_the_state(self):
        env = ortamp.OrtampEnv(num_objects=5, render_width=320, render_height=240)
        with self.assertRaisesRegex(ortamp.OrtampError, "render before reset"):
            env.render()
        env.reset(seed=3)
        front = env.render()
        self.assertEqual(front.shape, (240, 320, 3))
        self.assertEqual(front.dtype, np.uint8)
        self.assertGreater(front.std(), 10)  # a scene, not a blank frame
        top = ortamp.OrtampEnv(num_objects=5, render_view="top", render_width=320,
                               render_height=240)
        top.reset(seed=3)
        self.assertFalse(np.array_equal(front, top.render()))
        # The target is drawn red: seen from the top, some pixels are clearly red.
        img = top.render().astype(int)
        self.assertGreater(((img[..., 0] > 150) & (img[..., 1] < 80) & (img[..., 2] < 80)).sum(), 20)


class Vector(unittest.TestCase):
    def test_the_vector_env_gives_the_records_of_n_single_envs(self):
        n, objects, steps = 3, 5, 14  # past M_a = 5: every env resets automatically
        vec = ortamp.VectorEnv(n, num_objects=objects, workers=2)
        singles = [ortamp.OrtampEnv(num_objects=objects) for _ in range(n)]
        obs, infos = vec.reset(seed=20)
        self.assertEqual(obs.shape, (n, 2 * objects))
        self.assertTrue(vec.observation_space.contains(obs))
        for i, env in enumerate(singles):
            o, info = env.reset(seed=20 + i)
            np.testing.assert_array_equal(obs[i], o)
            self.assertEqual(infos["episode_seed"][i], 20 + i)
        rng = np.random.default_rng(5)
        ended = 0
        for _ in range(steps):
            batch = {"object": rng.integers(objects, size=n),
                     "continuous": rng.uniform(-1, 1, (n, 4)).astype(np.float32)}
            obs, rewards, terminated, truncated, infos = vec.step(batch)
            for i, env in enumerate(singles):
                o, r, te, tr, info = env.step({"object": int(batch["object"][i]),
                                               "continuous": batch["continuous"][i]})
                self.assertEqual(rewards[i], r)
                self.assertEqual(terminated[i], te)
                self.assertEqual(truncated[i], tr)
                if te or tr:
                    ended += 1
                    self.assertTrue(infos["_final_observation"][i])
                    np.testing.assert_array_equal(infos["final_observation"][i], o)
                    assert_infos_equal(self, infos["final_info"][i], info)
                    o, _ = env.reset()
                else:
                    self.assertFalse(infos["_final_observation"][i] if "_final_observation" in infos else False)
                    self.assertEqual(infos["failure"][i], info["failure"])
                    self.assertEqual(infos["relocated"][i], info["relocated"])
                np.testing.assert_array_equal(obs[i], o)
        self.assertGreaterEqual(ended, n * 2)

    def test_a_bad_action_in_a_batch_moves_no_env(self):
        vec = ortamp.VectorEnv(2, num_objects=5, workers=2)
        vec.reset(seed=1)
        with self.assertRaisesRegex(ortamp.OrtampError, "env 1: action object 7 is out of range"):
            vec.step({"object": np.array([1, 7]), "continuous": np.zeros((2, 4))})
        with self.assertRaisesRegex(ortamp.OrtampError, r"must have shape \(2, 4\)"):
            vec.step({"object": np.array([1, 1]), "continuous": np.zeros((2, 3))})
        with self.assertRaisesRegex(ortamp.OrtampError, "array of integers"):
            vec.step({"object": np.array([1.0, 1.0]), "continuous": np.zeros((2, 4))})
        _, _, _, _, infos = vec.step({"object": np.array([1, 1]), "continuous": np.zeros((2, 4))})
        np.testing.assert_array_equal(infos["actions_taken"], [1, 1])
        with self.assertRaisesRegex(ortamp.OrtampError, "num_envs must be at least 1"):
            ortamp.VectorEnv(0, num_objects=5)
        with ortamp.VectorEnv(2, num_objects=5, workers=1) as v:  # Gymnasium's context manager
            self.assertEqual(v.reset(seed=4)[0].shape, (2, 10))


class PythonAgentInTheBench(unittest.TestCase):
    def test_a_python_agent_lands_in_table_1_beside_a_cpp_agent(self):
        from ortamp import bench

        spec = "python:" + os.path.join(SOURCE, "examples", "python", "random_agent.py") + ":RandomAgent"
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "bench")
            rc = bench.main(["--agents", spec + ",random", "--objects", "5", "--episodes", "3",
                             "--out", out, "--no-plots"])
            self.assertEqual(rc, 0)
            with open(os.path.join(out, "table1.md")) as f:
                table = f.read()
            self.assertIn("python_random", table)
            self.assertIn("random", table)
            with open(os.path.join(out, "episodes.csv")) as f:
                rows = [r for r in csv.DictReader(f) if r["agent"] == "python_random"]
            self.assertEqual(len(rows), 3)
            for r in rows:
                self.assertGreater(float(r["planning_ms"]), 0)
                self.assertEqual(r["error"], "")
                self.assertGreaterEqual(int(r["attempts"]), 1)

    def test_a_python_agent_that_raises_gets_the_error_in_its_records(self):
        from ortamp import bench

        class Broken:
            name = "python_broken"

            def act(self, obs):
                raise RuntimeError("no idea")

        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "bench")
            bench.run([Broken], objects=[5], episodes=2, out=out, plots=False)
            with open(os.path.join(out, "episodes.csv")) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(len(rows), 2)
            for r in rows:
                self.assertEqual(r["success"], "0")
                self.assertIn("python_broken.act raised RuntimeError: no idea", r["error"])

    def test_bad_agent_specs_fail_with_one_line(self):
        from ortamp import bench

        with tempfile.TemporaryDirectory() as tmp:
            for spec, pattern in (("python:/nonexistent.py:A", "no file"),
                                  ("python:" + __file__ + ":NoSuchClass", "defines no class"),
                                  ("python:x", "python:PATH.py:CLASS"),
                                  ("no_such_agent", "no_such_agent")):
                with self.assertRaisesRegex(ortamp.OrtampError, pattern):
                    bench.run([spec], objects=[5], episodes=1, out=os.path.join(tmp, "b"), plots=False)


if __name__ == "__main__":
    unittest.main()
