function opts = snaprom_options(caller, opts, args)
% SNAPROM_OPTIONS  Name/value pairs in args (a cell) over the defaults in the struct opts;
%   names are case-insensitive, unknown names are an error naming the known ones.
  if mod(numel(args), 2) ~= 0
    error('snaprom:input', '%s: options come as name/value pairs', caller);
  end
  known = fieldnames(opts);
  for i = 1:2:numel(args)
    name = args{i};
    if ~ischar(name) || ~isfield(opts, lower(name))
      error('snaprom:input', '%s: unknown option ''%s'' (known: %s)', caller, num2str(name), strjoin(known', ', '));
    end
    opts.(lower(name)) = args{i + 1};
  end
end
