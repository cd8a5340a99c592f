function [sys, m] = snaprom_lpv_ss(S, rho, varargin)
% SNAPROM_LPV_SS  Standard state-space form (ss objects) of a snaprom LPV model at frozen parameters.
%
%   sys = snaprom_lpv_ss(S)             1 x n_g cell of ss objects, sys{j} at grid point j
%   [sys, m] = snaprom_lpv_ss(S, rho)   one ss at rho (1 x n_rho), the local model interpolated as
%                                       snaprom_lpv_simulate does; m is that local model
%   ... = snaprom_lpv_ss(S, rho, 'p_term', 'drop' | 'delay', 'out_of_grid', policy)   ([] rho: grid)
%
%   S = load('M.mat') of `snaprom export M.h5 --format mat -o M.mat`. Needs ss() (MATLAB Control
%   System Toolbox, or Octave's control package, loaded here if needed). A cell array, not an ss
%   array, because Octave's control package has no model arrays ([sys1, sys2] would concatenate).
%
%   The local model (deviations ut = u - ubar, yt = y - ybar, libsrc/lpv/local_model.h)
%     z_k+1 = F z_k + G ut_k + L ut_k+1,   yt_k = H z_k + D ut_k + P ut_k+1
%   has the input at k+1 in it. With xi_k = z_k - L ut_k:
%     xi_k+1 = F xi_k + (G + F L) ut_k,    yt_k = H xi_k + (D + H L) ut_k + P ut_k+1
%   so A = F, B = G + F L, C = H, D' = D + H L, and the initial state is xi_0 = z_0 - L ut_0.
%   The term P ut_k+1 needs the next input and has no standard (causal, same-time) form:
%     'drop'  (default) leaves it out; with P ~= 0 a warning is issued. The dropped part of the
%             transfer function is exactly z*P (a one-step lead): an output error P ut_k+1 at every
%             sample, of gain sigma_max(P) at every frequency including DC.
%     'delay' realises the output one sample late exactly: state s_k = [xi_k-1; ut_k-1],
%             A = [F, G + F L; 0, 0], B = [0; I], C = [H, D + H L], D' = P, so that output k is
%             yt_k-1 (lsim from s = [xi_0; ut_0] with inputs ut_1, ut_2, ... gives yt_0, yt_1, ...).
%   dt = 0 (continuous-time models): L = P = 0 and ss(F, G, H, D) is continuous.
  if exist('OCTAVE_VERSION', 'builtin') && ~exist('ss', 'file')
    pkg('load', 'control');
  end
  M = snaprom_model_prepare(S, 'snaprom_lpv_ss');
  opts = snaprom_options('snaprom_lpv_ss', struct('p_term', 'drop', 'out_of_grid', M.out_of_grid), varargin);
  if ~any(strcmp(opts.p_term, {'drop', 'delay'}))
    error('snaprom:input', 'snaprom_lpv_ss: p_term = ''%s'', expected drop or delay', opts.p_term);
  end
  if nargin >= 2 && ~isempty(rho)
    [m, outside] = snaprom_model_at(M, rho, opts.out_of_grid);
    if outside
      warning('snaprom:outside_grid', 'snaprom_lpv_ss: rho outside the grid (%s)', opts.out_of_grid);
    end
    sys = standard_form(m, M, opts.p_term);
    warn_dropped(max(abs(m.P(:))), M, opts.p_term);
    return;
  end
  sys = cell(1, M.ng);
  pmax = 0;
  for j = 1:M.ng
    m = local(M, j);
    sys{j} = standard_form(m, M, opts.p_term);
    pmax = max([pmax; abs(m.P(:))]);
  end
  warn_dropped(pmax, M, opts.p_term);
end

function warn_dropped(pmax, M, p_term)
  if pmax > 0 && strcmp(p_term, 'drop') && M.dt ~= 0
    warning('snaprom:p_dropped', ['snaprom_lpv_ss: P ~= 0 (max |P| = %.3g) dropped: the output misses ' ...
            'P ut_k+1 (transfer function z*P); use ''p_term'', ''delay'' for an exact one-sample-late realisation'], ...
            pmax);
  end
end

function m = local(M, j)
  for i = 1:numel(M.members)
    k = M.members{i};
    m.(k) = reshape(M.value.(k)(:, j), M.shape.(k));
  end
end

function sys = standard_form(m, M, p_term)
  A = m.F;
  B = m.G + m.F * m.L;
  C = m.H;
  Dp = m.D + m.H * m.L;
  if M.dt == 0
    sys = ss(A, m.G, C, m.D);
    return;
  end
  if strcmp(p_term, 'delay')
    sys = ss([A, B; zeros(M.nu, M.nz + M.nu)], [zeros(M.nz, M.nu); eye(M.nu)], [C, Dp], m.P, M.dt);
    return;
  end
  sys = ss(A, B, C, Dp, M.dt);
end
