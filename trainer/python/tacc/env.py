"""tacc.ParallelEnv: the swarm's communication gates as a multi-agent environment with the shape
of PettingZoo's Parallel API (without depending on PettingZoo).

One step is one decision point, not one frame. The agents' computation rounds end at different
frames (each round takes a random number of frames, paper section III-A: the asynchrony of
ACBBA), so in a given frame only the agents whose round ends there with something to send decide
whether to transmit. The environment runs frame after frame until such a frame, and stops there:
`agents` lists the agents deciding in it and the observations are theirs. step() completes that
frame with their actions and runs on to the next decision frame, so the reward of a step is the
shared reward summed over every frame run since the previous step. The safety floor of the
protocol (agent/gate/gate.hpp) applies: after K rounds held back in a row an agent's message goes
out whatever its action (infos' "forced").
"""

import os

from tacc import _core

ACTIONS = ("hold", "transmit")


class ParallelEnv:
    """ParallelEnv(scenario, seed=None, frames=0, reward="eq3", frames_csv=False, feature_set=None,
    news_fits=False).

    scenario: a scenario file (launch/scenarios/*.json); seed: the episode seed (None: the file's
    own), as tacc_channel --seed and tacc_eval's seeds use it; frames: the episode length (0: the
    scenario's episode_frames); reward: "eq3" (the paper's eq. 3), "conflicts" (minus the summed
    conflicts of every frame, as tacc_trainer --reward conflicts) or "conflict-share" (minus eq.
    19's conflict ratio per frame); frames_csv: keep frames.csv's
    text as tacc_channel writes it (frames_csv()); feature_set: the observation's feature set, 1
    to 3 (None: the latest, tacc.latest_feature_set); a policy that drives the agents must read the
    same set (Policy.feature_set: the shipped swarm_30uav.pb and sar_10uav_20tasks.pb read set 1,
    tacc_general2.pb and tacc_general3.pb set 2, tacc_general4.pb set 3); news_fits: the
    news-fits rule (agent/gate/gate.hpp): an agent whose news fits the last frame's free slots
    sends it without being asked, so it is not among `agents` then. A policy file with the rule
    is deployed so (Policy.news_fits: tacc_general9.pb, the default tacc_general.pb): pass
    news_fits=policy.news_fits to drive the agents as tacc_eval and tacc_channel do."""

    metadata = {"name": "tacc_gate_v0", "is_parallelizable": True}

    def __init__(self, scenario, seed=None, frames=0, reward="eq3", frames_csv=False,
                 feature_set=None, news_fits=False):
        self._file = _core.ScenarioFile.load(os.fspath(scenario))
        self._seed = self._file.seed if seed is None else int(seed)
        self._frames = int(frames)
        self._reward = reward
        self._frames_csv = bool(frames_csv)
        self._feature_set = _core.latest_feature_set if feature_set is None else int(feature_set)
        self._news_fits = bool(news_fits)
        names = _core.feature_names_of(self._feature_set)  # ValueError for an unknown set
        n = self._file.agents(self._seed)
        self.possible_agents = [f"uav_{i}" for i in range(n)]
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.agents = []
        self._episode = None
        self._observation_space = {
            "kind": "box",
            "shape": (_core.observation_size,),
            "dtype": "float64",
            "low": 0.0,
            "high": 1.0,
            "feature_set": self._feature_set,
            "features": list(names),
        }
        self._action_space = {"kind": "discrete", "n": 2, "actions": ACTIONS}

    def observation_space(self, agent):
        """The gate's observation: observation_size features in [0, 1], in the order of
        feature_names (agent/gate/features.hpp)."""
        self._check_agent(agent)
        return self._observation_space

    def action_space(self, agent):
        """0 = hold back what the round has to send, 1 = transmit it."""
        self._check_agent(agent)
        return self._action_space

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    @property
    def frame(self):
        """The frame the deciding agents decide in (the last frame once the episode is over)."""
        return self._live().frame

    def reset(self, seed=None, options=None):
        """Starts an episode (seed: the episode seed; None: the last one given). Returns
        (observations, infos) of the agents that decide first."""
        del options
        if seed is not None:
            self._seed = int(seed)
        self._episode = _core.Episode(self._file, self._seed, self._frames, self._reward,
                                      self._frames_csv, self._feature_set, self._news_fits)
        self.agents, observations, infos = self._episode.env_first(self.possible_agents)
        return observations, infos

    def step(self, actions):
        """actions: {agent: 0/1 or bool} for exactly the agents in `agents`. Returns
        (observations, rewards, terminations, truncations, infos): observations of the next
        deciding agents; rewards, terminations, truncations and infos for every possible agent
        (the reward is shared). The episode ends at its frame limit: truncations are then all
        True (terminations stay False) and `agents` is empty."""
        episode = self._live()
        if not self.agents:  # nobody decides only once the episode is over
            raise ValueError("step: the episode is over (call reset)")
        # One call completes the frame and builds the five dicts (tacc_core.cpp's env_step).
        out = episode.env_step(actions if type(actions) is dict else dict(actions),
                               self.possible_agents)
        if out is None:
            missing = [a for a in self.agents if a not in actions]
            extra = [a for a in actions if a not in self.agents]
            raise ValueError(
                f"step: needs an action for exactly the deciding agents {self.agents} "
                f"(missing {missing}, not deciding now {extra})")
        self.agents = out[0]
        return out[1:]

    def frames_csv(self):
        """frames.csv of the episode so far, as tacc_channel writes it (needs frames_csv=True)."""
        if not self._frames_csv:
            raise ValueError("frames_csv: the environment was made with frames_csv=False")
        return self._live().frames_csv()

    def episode_figures(self):
        """The episode's figures so far (conflict ratio, bytes per frame, convergence frame,
        total reward, the bytes before and from the convergence frame on, ...), as tacc_eval
        computes them."""
        return self._live().outcome()

    def close(self):
        self._episode = None
        self.agents = []

    def _live(self):
        if self._episode is None:
            raise ValueError("the environment has no episode (call reset)")
        return self._episode

    def _check_agent(self, agent):
        if agent not in self._index:
            raise KeyError(f"unknown agent {agent!r} (possible_agents: uav_0..uav_"
                           f"{len(self.possible_agents) - 1})")
