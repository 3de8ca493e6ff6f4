import numpy as np, gymnasium as gym, envs, sys  # noqa: F401  (envs registers the env)
out={}
for tag,kw,seed,act in [("default",{},3,0.0),("paper_drop",{"scenario":"paper"},0,-10.0),("crush",{"scenario":"paper","impulse_rate_hz":0.0},4,10.0),("pour",{"pour_probability":1.0},7,1.0),("period1",{"policy_period_ms":1,"fsr_history_ms":8,"episode_duration_s":0.3},5,0.5),("features",{"feature_groups":["fsr_window","weight_fft","slip_dwt","grip_decline","true_mass"]},9,2.0)]:
    env=gym.make("prosgrasp/ProstheticGrasp-v1", **kw)
    obs,info=env.reset(seed=seed); O=[obs]; R=[]; I=[]
    rng=np.random.default_rng(seed)
    done=False
    while not done:
        a=np.array([act+rng.uniform(-1,1)],np.float32)
        obs,r,te,tr,info=env.step(a); done=te or tr
        O.append(obs); R.append(r); I.append([info["true_force_n"], info["grip_force_n"], info["normal_force_n"], info["slip_velocity_m_s"], info["slip_distance_m"], info["true_mass_kg"], float(info["dropped"]), float(info["crushed"]), info["time_s"], len(info["slip_onsets_s"]), len(info["disturbance_events"])])
    out[tag+"_obs"]=np.array(O); out[tag+"_rew"]=np.array(R); out[tag+"_info"]=np.array(I)
    print(tag, len(R), info["dropped"], info["crushed"], len(info["slip_onsets_s"]))
np.savez_compressed(sys.argv[1], **out)
